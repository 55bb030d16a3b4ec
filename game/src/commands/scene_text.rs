//! Edits of a scene file's text that keep everything else as it was: its comments, its
//! layout, the order of its fields. Input: the RON text, an entity's name, a field and
//! the field's new value as RON; output: the text with that value replaced (or the field
//! added after the entity's name). The caller parses the result and compares it with
//! the scene it meant to write, so a text this cannot edit is an error, never a wrong
//! file.

use anyhow::{bail, Result};

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Open,
    Close,
    Comma,
    Colon,
    Ident(String),
    Text(String),
    /// A number or anything else between separators.
    Other,
}

/// Tokens with their byte spans; comments and white space left out.
fn tokens(text: &str) -> Result<Vec<(Token, usize, usize)>> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        match c {
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                // RON block comments nest.
                let mut depth = 0;
                loop {
                    if i + 1 >= bytes.len() {
                        bail!("a block comment is not closed");
                    }
                    if bytes[i] == b'/' && bytes[i + 1] == b'*' {
                        depth += 1;
                        i += 2;
                    } else if bytes[i] == b'*' && bytes[i + 1] == b'/' {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
            b'"' => {
                let mut value = String::new();
                i += 1;
                loop {
                    match bytes.get(i) {
                        None => bail!("a string is not closed"),
                        Some(b'"') => break,
                        Some(b'\\') => {
                            value.push(*bytes.get(i + 1).unwrap_or(&b'\\') as char);
                            i += 2;
                        }
                        Some(_) => {
                            let ch = text[i..].chars().next().expect("in bounds");
                            value.push(ch);
                            i += ch.len_utf8();
                        }
                    }
                }
                i += 1;
                out.push((Token::Text(value), start, i));
            }
            b'(' | b'[' | b'{' => {
                i += 1;
                out.push((Token::Open, start, i));
            }
            b')' | b']' | b'}' => {
                i += 1;
                out.push((Token::Close, start, i));
            }
            b',' => {
                i += 1;
                out.push((Token::Comma, start, i));
            }
            b':' => {
                i += 1;
                out.push((Token::Colon, start, i));
            }
            _ => {
                while i < bytes.len() && !b" \t\r\n()[]{},:\"/".contains(&bytes[i]) {
                    i += 1;
                }
                if i == start {
                    i += 1; // a lone '/'
                }
                let word = &text[start..i];
                let token = if word.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
                    Token::Ident(word.to_string())
                } else {
                    Token::Other
                };
                out.push((token, start, i));
            }
        }
    }
    Ok(out)
}

/// The index of the token closing the group opened at `open`.
fn matching_close(tokens: &[(Token, usize, usize)], open: usize) -> Result<usize> {
    let mut depth = 0;
    for (i, (t, _, _)) in tokens.iter().enumerate().skip(open) {
        match t {
            Token::Open => depth += 1,
            Token::Close => {
                depth -= 1;
                if depth == 0 {
                    return Ok(i);
                }
            }
            _ => {}
        }
    }
    bail!("unbalanced brackets")
}

/// `text` with entity `entity`'s `field` set to `value` (RON).
pub fn set_entity_field(text: &str, entity: &str, field: &str, value: &str) -> Result<String> {
    let toks = tokens(text)?;
    let named: Vec<usize> = (0..toks.len().saturating_sub(2))
        .filter(|&i| {
            toks[i].0 == Token::Ident("name".into())
                && toks[i + 1].0 == Token::Colon
                && toks[i + 2].0 == Token::Text(entity.to_string())
        })
        .collect();
    let &[name_at] = named.as_slice() else {
        bail!("{} entities named `{entity}` in the text (one expected)", named.len());
    };
    // The entity's own group: the nearest bracket left open before its name.
    let mut depth = 0;
    let mut open = None;
    for i in (0..name_at).rev() {
        match toks[i].0 {
            Token::Close => depth += 1,
            Token::Open if depth == 0 => {
                open = Some(i);
                break;
            }
            Token::Open => depth -= 1,
            _ => {}
        }
    }
    let open = open.ok_or_else(|| anyhow::anyhow!("entity `{entity}` is not inside brackets"))?;
    let close = matching_close(&toks, open)?;
    // The field among the entity's own fields (depth 1 inside its group).
    let mut depth = 0;
    let mut i = open + 1;
    while i < close {
        match &toks[i].0 {
            Token::Open => depth += 1,
            Token::Close => depth -= 1,
            Token::Ident(word) if depth == 0 && word == field && toks[i + 1].0 == Token::Colon => {
                // The value runs to the next comma or the group's end at this depth.
                let first = i + 2;
                let mut j = first;
                let mut inner = 0;
                while j < close {
                    match toks[j].0 {
                        Token::Open => inner += 1,
                        Token::Close => inner -= 1,
                        Token::Comma if inner == 0 => break,
                        _ => {}
                    }
                    j += 1;
                }
                if j == first {
                    bail!("entity `{entity}`: field `{field}` has no value");
                }
                let (start, end) = (toks[first].1, toks[j - 1].2);
                return Ok(format!("{}{value}{}", &text[..start], &text[end..]));
            }
            _ => {}
        }
        i += 1;
    }
    // No such field: add it after the name, on a line of its own when the entity's
    // fields are on lines of their own.
    let after_name = toks[name_at + 2].2;
    let (insert_at, needs_comma) = match toks.get(name_at + 3) {
        Some((Token::Comma, _, end)) => (*end, false),
        _ => (after_name, true),
    };
    let line_start = text[..toks[name_at].1].rfind('\n').map_or(0, |n| n + 1);
    let indent = &text[line_start..toks[name_at].1];
    let own_lines = indent.chars().all(char::is_whitespace) && text[toks[open].2..toks[name_at].1].contains('\n');
    let lead = if needs_comma { "," } else { "" };
    let insert = if own_lines {
        format!("{lead}\n{indent}{field}: {value},")
    } else {
        format!("{lead} {field}: {value},")
    };
    let mut out = text.to_string();
    out.insert_str(insert_at, &insert);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"(
    entities: [
        // The hall's probe: keep this comment.
        (
            name: "hall_probe",
            transform: (translation: (0.0, 2.5, 0.0), scale: (16.0, 5.0, 12.0)), // size
            probe: Some((bake_point: Some((0.0, 1.7, 2.0)))),
        ),
        (name: "lamp", light: Some((kind: Point, intensity: 2.0))),
        (name: "probe_text", /* "name: \"hall_probe\"" in a comment */ mesh: Some(Primitive(Cube))),
    ],
)"#;

    #[test]
    fn replaces_one_field_and_keeps_the_rest_of_the_text() {
        let out = set_entity_field(TEXT, "hall_probe", "transform", "(translation: (1.0, 2.0, 3.0))").unwrap();
        assert_eq!(
            out,
            TEXT.replace(
                "(translation: (0.0, 2.5, 0.0), scale: (16.0, 5.0, 12.0))",
                "(translation: (1.0, 2.0, 3.0))"
            )
        );
        let out = set_entity_field(TEXT, "hall_probe", "probe", "None").unwrap();
        assert!(out.contains("            probe: None,\n"), "{out}");
    }

    #[test]
    fn adds_a_missing_field_in_the_entitys_layout() {
        let out = set_entity_field(TEXT, "lamp", "transform", "(translation: (1.0, 0.0, 0.0))").unwrap();
        assert!(
            out.contains(r#"(name: "lamp", transform: (translation: (1.0, 0.0, 0.0)), light:"#),
            "{out}"
        );
        let multi = TEXT.replace(
            "            transform: (translation: (0.0, 2.5, 0.0), scale: (16.0, 5.0, 12.0)), // size\n",
            "",
        );
        let out = set_entity_field(&multi, "hall_probe", "transform", "(scale: (2.0, 2.0, 2.0))").unwrap();
        assert!(
            out.contains("            name: \"hall_probe\",\n            transform: (scale: (2.0, 2.0, 2.0)),\n            probe:"),
            "{out}"
        );
    }

    #[test]
    fn names_in_comments_and_missing_names_are_not_edited() {
        assert!(set_entity_field(TEXT, "nobody", "transform", "()").is_err());
        let doubled = TEXT.replace("\"lamp\"", "\"hall_probe\"");
        assert!(set_entity_field(&doubled, "hall_probe", "transform", "()").is_err());
        assert!(set_entity_field("(entities: [(name: \"a\", mesh: /* open", "a", "mesh", "None").is_err());
    }
}
