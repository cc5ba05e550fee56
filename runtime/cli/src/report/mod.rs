//! A report as one document model (headings, paragraphs, tables, figures), rendered as Markdown
//! and as a self-contained HTML page (figures embedded as data URIs). Generic over what it
//! reports: the study writes its `report.md` and `report.html` with it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;

/// A block of the report.
#[derive(Debug, Clone)]
pub enum Block {
    /// A heading of the given level (1–3).
    Heading(u8, String),
    /// A paragraph of plain text (Markdown inline syntax `code` and **bold** allowed).
    Para(String),
    /// A table: caption, header, rows.
    Table { caption: String, header: Vec<String>, rows: Vec<Vec<String>> },
    /// A figure: caption and the stem of its `.svg`/`.png` pair, relative to the report folder.
    Figure { caption: String, stem: PathBuf },
}

/// The whole report.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Blocks in order.
    pub blocks: Vec<Block>,
}

impl Report {
    /// Appends a heading.
    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }
    /// Appends a paragraph.
    pub fn para(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Para(text.into()));
    }
    /// Appends a table.
    pub fn table(&mut self, caption: impl Into<String>, header: Vec<String>, rows: Vec<Vec<String>>) {
        self.blocks.push(Block::Table { caption: caption.into(), header, rows });
    }
    /// Appends a figure by the stem of its files, relative to the report folder.
    pub fn figure(&mut self, caption: impl Into<String>, stem: impl Into<PathBuf>) {
        self.blocks.push(Block::Figure { caption: caption.into(), stem: stem.into() });
    }

    /// Renders Markdown; figures link the PNG and the SVG.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(s, "{} {t}\n", "#".repeat((*l).clamp(1, 6) as usize));
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "{t}\n");
                }
                Block::Table { caption, header, rows } => {
                    let _ = writeln!(s, "**{caption}**\n");
                    let _ = writeln!(s, "| {} |", header.join(" | "));
                    let _ = writeln!(s, "|{}", header.iter().map(|_| "---|").collect::<String>());
                    for r in rows {
                        let _ = writeln!(s, "| {} |", r.join(" | "));
                    }
                    s.push('\n');
                }
                Block::Figure { caption, stem } => {
                    let png = stem.with_extension("png");
                    let svg = stem.with_extension("svg");
                    let _ = writeln!(
                        s,
                        "![{caption}]({})\n\n*{caption}* ([SVG]({}))\n",
                        png.display(),
                        svg.display()
                    );
                }
            }
        }
        s
    }

    /// Renders a self-contained HTML page; PNGs are read from `dir` and embedded.
    pub fn to_html(&self, title: &str, dir: &Path) -> std::io::Result<String> {
        let mut s = String::new();
        let _ = write!(
            s,
            "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
             body{{font-family:sans-serif;max-width:1200px;margin:2em auto;line-height:1.45;padding:0 1em}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #999;padding:3px 8px;text-align:right}}\
             th{{background:#eee}}td:first-child,th:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #ddd}}\
             figcaption{{font-style:italic;margin-bottom:1.5em}}caption{{font-weight:bold;text-align:left}}</style></head><body>\n",
            esc(title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let l = (*l).clamp(1, 6);
                    let _ = writeln!(s, "<h{l}>{}</h{l}>", inline(t));
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "<p>{}</p>", inline(t));
                }
                Block::Table { caption, header, rows } => {
                    let _ = write!(s, "<table><caption>{}</caption><tr>", inline(caption));
                    for h in header {
                        let _ = write!(s, "<th>{}</th>", inline(h));
                    }
                    s.push_str("</tr>\n");
                    for r in rows {
                        s.push_str("<tr>");
                        for c in r {
                            let _ = write!(s, "<td>{}</td>", inline(c));
                        }
                        s.push_str("</tr>\n");
                    }
                    s.push_str("</table>\n");
                }
                Block::Figure { caption, stem } => {
                    let png = std::fs::read(dir.join(stem.with_extension("png")))?;
                    let data = base64::engine::general_purpose::STANDARD.encode(png);
                    let _ = writeln!(
                        s,
                        "<figure><img alt=\"{a}\" src=\"data:image/png;base64,{data}\"><figcaption>{c}</figcaption></figure>",
                        a = esc(caption),
                        c = inline(caption)
                    );
                }
            }
        }
        s.push_str("</body></html>\n");
        Ok(s)
    }
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Escapes HTML and turns `code` and **bold** into tags.
fn inline(t: &str) -> String {
    let t = esc(t);
    let mut out = String::new();
    let mut code = false;
    let mut bold = false;
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '`' => {
                out.push_str(if code { "</code>" } else { "<code>" });
                code = !code;
            }
            '*' if !code && chars.peek() == Some(&'*') => {
                chars.next();
                out.push_str(if bold { "</b>" } else { "<b>" });
                bold = !bold;
            }
            c => out.push(c),
        }
    }
    if code {
        out.push_str("</code>");
    }
    if bold {
        out.push_str("</b>");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_carry_every_block() {
        let mut r = Report::default();
        r.heading(1, "Study");
        r.para("uses `faac` and **bold** <tags>");
        r.table("T", vec!["a".into(), "b".into()], vec![vec!["1".into(), "2".into()]]);
        let md = r.to_markdown();
        assert!(md.contains("# Study"));
        assert!(md.contains("| a | b |\n|---|---|\n| 1 | 2 |"));
        let html = r.to_html("x", Path::new(".")).unwrap();
        assert!(
            html.contains("<code>faac</code>")
                && html.contains("<b>bold</b>")
                && html.contains("&lt;tags&gt;")
        );
        assert!(html.contains("<td>1</td><td>2</td>"));
    }
}
