//! A bake key's parts by entity name, as a bake folder keeps them beside a bake
//! (`<probe>.parts`): what says which entities changed when a bake's key no longer
//! matches (`key.rs` makes them: `KeyParts::named`). Messages only; whether a bake is
//! current is the key's alone. Input: the parts, or a parts file's text; output: the
//! text, and what changed between two bakes' parts, in words.

/// [`KeyParts`] by entity name: what a bake folder keeps beside a bake
/// (`<probe>.parts`), to say which entities changed when its key no longer matches.
/// Messages only: whether a bake is current is the key's alone.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NamedParts {
    pub rest: u64,
    pub draws: std::collections::BTreeMap<String, u64>,
}

/// The first line of a parts file.
const PARTS_HEADER: &str = "lc-engine bake key parts 1";

impl NamedParts {
    /// As text: a header, `rest HEX`, then a line `HEX NAME` per entity.
    pub fn to_text(&self) -> String {
        let mut out = format!("{PARTS_HEADER}\nrest {:016x}\n", self.rest);
        for (name, part) in &self.draws {
            // A name is one line of the file: one with a line break is left out.
            if !name.contains(['\n', '\r']) {
                out.push_str(&format!("{part:016x} {name}\n"));
            }
        }
        out
    }

    /// From [`NamedParts::to_text`]'s text; None when it is not that.
    pub fn from_text(text: &str) -> Option<NamedParts> {
        let mut lines = text.lines();
        if lines.next()? != PARTS_HEADER {
            return None;
        }
        let rest = u64::from_str_radix(lines.next()?.strip_prefix("rest ")?, 16).ok()?;
        let mut draws = std::collections::BTreeMap::new();
        for line in lines {
            let (part, name) = line.split_once(' ')?;
            draws.insert(name.to_string(), u64::from_str_radix(part, 16).ok()?);
        }
        Some(NamedParts { rest, draws })
    }

    /// What changed from `old` to these parts, in words, one entry per entity: the rest
    /// first, then the entities that changed in sight (what was edited, mostly), then
    /// those that came into sight, then those that left it; by name within each.
    pub fn changes_since(&self, old: &NamedParts) -> Vec<String> {
        let mut out = Vec::new();
        if self.rest != old.rest {
            out.push("the probe's bake point or size, or the engine's shaders".to_string());
        }
        let (mut came, mut went) = (Vec::new(), Vec::new());
        let names: std::collections::BTreeSet<&String> = self.draws.keys().chain(old.draws.keys()).collect();
        for name in names {
            match (old.draws.get(name), self.draws.get(name)) {
                (Some(a), Some(b)) if a != b => out.push(format!("`{name}` changed")),
                (None, Some(_)) => came.push(format!("`{name}` came into sight (moved, shown or added)")),
                (Some(_), None) => went.push(format!("`{name}` went out of sight (moved, hidden or removed)")),
                _ => {}
            }
        }
        out.extend(came);
        out.extend(went);
        out
    }
}

/// [`NamedParts::changes_since`] as one clause: the first few, and how many more.
pub fn describe_changes(changes: &[String]) -> String {
    const SHOWN: usize = 4;
    let mut text = changes.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(", ");
    if changes.len() > SHOWN {
        text.push_str(&format!(" and {} more", changes.len() - SHOWN));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(draws: &[(&str, u64)], rest: u64) -> NamedParts {
        NamedParts {
            rest,
            draws: draws.iter().map(|(n, p)| (n.to_string(), *p)).collect(),
        }
    }

    #[test]
    fn parts_read_back_as_written_and_anything_else_reads_as_none() {
        let p = parts(&[("wall north", 7), ("door", u64::MAX)], 42);
        assert_eq!(NamedParts::from_text(&p.to_text()), Some(p));
        for text in [
            "",
            "lc-engine bake key parts 2\nrest 0\n",
            "lc-engine bake key parts 1\nrest zz\n",
        ] {
            assert_eq!(NamedParts::from_text(text), None, "{text:?}");
        }
        // A name holding a line break is left out, not split into a bogus entry.
        let odd = parts(&[("a\nb", 1)], 0);
        assert_eq!(NamedParts::from_text(&odd.to_text()), Some(parts(&[], 0)));
    }

    #[test]
    fn changes_name_the_changed_entities_first_then_those_that_came_and_went() {
        let old = parts(&[("door", 1), ("lamp", 2), ("wall", 3)], 9);
        let new = parts(&[("crate", 5), ("door", 1), ("wall", 4)], 9);
        assert_eq!(
            new.changes_since(&old),
            [
                "`wall` changed",
                "`crate` came into sight (moved, shown or added)",
                "`lamp` went out of sight (moved, hidden or removed)",
            ]
        );
        assert!(new.changes_since(&new).is_empty());
        let moved = NamedParts {
            rest: 10,
            ..new.clone()
        };
        assert_eq!(
            moved.changes_since(&new)[0],
            "the probe's bake point or size, or the engine's shaders"
        );
        let many: Vec<String> = (0..6).map(|i| format!("`e{i}` changed")).collect();
        assert_eq!(
            describe_changes(&many),
            "`e0` changed, `e1` changed, `e2` changed, `e3` changed and 2 more"
        );
    }
}
