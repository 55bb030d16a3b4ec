//! What `game check` writes for machines and people: JUnit XML (one testsuite per checks
//! file, one testcase per check, `<failure>` and `<skipped>` with their messages), and an
//! HTML report that works offline: a summary table, and for each View check the
//! approved image, the actual one and FLIP's error map side by side.

use super::results::{CheckResult, Outcome};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && !matches!(c, '\n' | '\t') => {}
            c => out.push(c),
        }
    }
    out
}

/// Results grouped by checks file, in order.
fn by_file(results: &[CheckResult]) -> Vec<(&Path, Vec<&CheckResult>)> {
    let mut groups: Vec<(&Path, Vec<&CheckResult>)> = Vec::new();
    for r in results {
        match groups.iter_mut().find(|(f, _)| *f == r.file.as_path()) {
            Some((_, list)) => list.push(r),
            None => groups.push((r.file.as_path(), vec![r])),
        }
    }
    groups
}

pub fn junit(results: &[CheckResult]) -> String {
    let count = |list: &[&CheckResult], o: Outcome| list.iter().filter(|r| r.outcome == o).count();
    let all: Vec<&CheckResult> = results.iter().collect();
    let total_time: f64 = results.iter().map(|r| r.seconds).sum();
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str(&format!(
        "<testsuites name=\"game check\" tests=\"{}\" failures=\"{}\" skipped=\"{}\" time=\"{total_time:.3}\">\n",
        all.len(),
        count(&all, Outcome::Fail),
        count(&all, Outcome::Skip)
    ));
    for (file, list) in by_file(results) {
        let time: f64 = list.iter().map(|r| r.seconds).sum();
        xml.push_str(&format!(
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" skipped=\"{}\" time=\"{time:.3}\">\n",
            escape(&file.display().to_string()),
            list.len(),
            count(&list, Outcome::Fail),
            count(&list, Outcome::Skip)
        ));
        let class = file
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("checks")
            .trim_end_matches(".checks.ron");
        for r in list {
            xml.push_str(&format!(
                "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\">\n",
                escape(class),
                escape(&r.name),
                r.seconds
            ));
            let text = format!("{} {}: {}", r.kind, r.figure, r.message);
            match r.outcome {
                Outcome::Pass | Outcome::Approved => {
                    xml.push_str(&format!("      <system-out>{}</system-out>\n", escape(&text)))
                }
                Outcome::Fail => xml.push_str(&format!(
                    "      <failure message=\"{}\" type=\"{}\">{}</failure>\n",
                    escape(&r.message),
                    r.kind,
                    escape(&text)
                )),
                Outcome::Skip => xml.push_str(&format!("      <skipped message=\"{}\"/>\n", escape(&r.message))),
            }
            xml.push_str("    </testcase>\n");
        }
        xml.push_str("  </testsuite>\n");
    }
    xml.push_str("</testsuites>\n");
    xml
}

/// `path` relative to `dir` when it lies inside it, else copied into `dir/images/`.
fn link(path: &Path, dir: &Path) -> Result<String> {
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (file, dir_abs) = (absolute(path), absolute(dir));
    let inside: PathBuf = match file.strip_prefix(&dir_abs) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => {
            let name = path
                .file_name()
                .map(PathBuf::from)
                .unwrap_or_else(|| "image.png".into());
            let copied = Path::new("images").join("approved").join(name);
            std::fs::create_dir_all(dir.join("images/approved"))?;
            std::fs::copy(path, dir.join(&copied)).with_context(|| format!("copying {}", path.display()))?;
            copied
        }
    };
    Ok(inside
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/"))
}

/// Writes `dir/index.html`; returns its path.
pub fn html(results: &[CheckResult], dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut page = String::from(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>game check</title>\n<style>\n\
         body{font-family:sans-serif;margin:1.5em;background:#fafafa}table{border-collapse:collapse}\n\
         td,th{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}\n\
         .pass{color:#176f2c}.fail{color:#b00020;font-weight:bold}.skip{color:#777}\n\
         figure{display:inline-block;margin:0 8px 8px 0}img{max-width:420px;border:1px solid #999}\n\
         </style></head><body>\n<h1>game check</h1>\n",
    );
    let failed = results.iter().filter(|r| r.outcome == Outcome::Fail).count();
    let skipped = results.iter().filter(|r| r.outcome == Outcome::Skip).count();
    let approved = results.iter().filter(|r| r.outcome == Outcome::Approved).count();
    page.push_str(&format!(
        "<p>{} passed, {failed} failed, {skipped} skipped, {approved} approved</p>\n",
        results.len() - failed - skipped - approved
    ));
    page.push_str("<table><tr><th>checks file</th><th>check</th><th>kind</th><th>result</th><th>figure</th><th>message</th></tr>\n");
    for r in results {
        let (class, word) = match r.outcome {
            Outcome::Pass => ("pass", "pass"),
            Outcome::Fail => ("fail", "FAIL"),
            Outcome::Skip => ("skip", "skip"),
            Outcome::Approved => ("skip", "approved"),
        };
        let anchor = if r.images.is_some() {
            format!("<a href=\"#{}\">{}</a>", escape(&r.name), escape(&r.name))
        } else {
            escape(&r.name)
        };
        page.push_str(&format!(
            "<tr><td>{}</td><td>{anchor}</td><td>{}</td><td class=\"{class}\">{word}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.file.display().to_string()),
            r.kind,
            escape(&r.figure),
            escape(&r.message)
        ));
    }
    page.push_str("</table>\n");
    for r in results {
        let Some(images) = &r.images else { continue };
        page.push_str(&format!(
            "<h2 id=\"{}\">{} <small>({}, {})</small></h2>\n<p>{}</p>\n",
            escape(&r.name),
            escape(&r.name),
            r.kind,
            escape(&r.file.display().to_string()),
            escape(&r.figure)
        ));
        let mut figure = |caption: &str, path: Option<&PathBuf>| -> Result<()> {
            match path {
                Some(p) => page.push_str(&format!(
                    "<figure><img src=\"{}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>\n",
                    escape(&link(p, dir)?)
                )),
                None => page.push_str(&format!("<figure><figcaption>{caption}: none</figcaption></figure>\n")),
            }
            Ok(())
        };
        let first = if r.kind == "Changes" {
            "without the change"
        } else {
            "approved"
        };
        let second = if r.kind == "Changes" {
            "with the change"
        } else {
            "actual"
        };
        figure(first, images.reference.as_ref())?;
        figure(second, Some(&images.actual))?;
        figure("FLIP error", images.difference.as_ref())?;
    }
    page.push_str("</body></html>\n");
    let index = dir.join("index.html");
    std::fs::write(&index, page).with_context(|| format!("writing {}", index.display()))?;
    Ok(index)
}
