//! A report as one document model (headings, paragraphs, lists, tables, figures and a contents
//! list), rendered as Markdown and as a self-contained HTML page. Generic over what it reports:
//! the study writes its `report.md` and `report.html` with it.
//!
//! One source, two renderings: every block is first written as Markdown ([`Report::to_markdown`]);
//! the HTML page is that Markdown rendered by `pulldown-cmark` (CommonMark with GitHub tables), block
//! by block, with four changes:
//! - raw HTML in the text is shown as text, never interpreted (a `<script>` in a cell stays text);
//! - every heading carries the id the contents list links to (GitHub's anchors, so the links of
//!   `report.md` work on GitHub too);
//! - a table's caption becomes its `<caption>`, and the table scrolls sideways when wide;
//! - a figure's PNG is embedded as a data URI, so the page needs no other file.
//!
//! Columns whose cells are all numbers (a number, optionally followed by a unit or a short note,
//! see [`numeric_cell`]) are right-aligned, in both renderings (the Markdown alignment row); every
//! other column, prose included, is left-aligned.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use pulldown_cmark::{CowStr, Event, Options, Parser, Tag, TagEnd};

mod slug;

pub use slug::slug;

/// The largest PNG a report embeds (bytes); a larger file is an error, not a silent cut.
pub const MAX_FIGURE_BYTES: u64 = 64 << 20;

/// A block of the report.
#[derive(Debug, Clone)]
pub enum Block {
    /// A heading of the given level (1–6).
    Heading(u8, String),
    /// A paragraph of Markdown inline text (`code`, **bold**, *emphasis*, links).
    Para(String),
    /// A bulleted list; each item is Markdown inline text.
    List(Vec<String>),
    /// A table: caption, header, rows (cells are Markdown inline text).
    Table {
        /// Caption (Markdown inline text).
        caption: String,
        /// Column names.
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
    },
    /// A figure: caption and the stem of its `.svg`/`.png` pair, relative to the report folder.
    Figure {
        /// Caption (Markdown inline text).
        caption: String,
        /// The files' stem.
        stem: PathBuf,
    },
    /// The contents list: a link to every level-2 and level-3 heading of the report.
    Contents,
}

/// The whole report.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Blocks in order.
    pub blocks: Vec<Block>,
}

/// Error of rendering the HTML page: a figure that cannot be embedded.
#[derive(Debug, thiserror::Error)]
#[error("cannot embed figure {path}: {message}")]
pub struct RenderError {
    /// The PNG file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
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
    /// Appends a bulleted list.
    pub fn list(&mut self, items: impl IntoIterator<Item = impl Into<String>>) {
        self.blocks.push(Block::List(items.into_iter().map(Into::into).collect()));
    }
    /// Appends a table.
    pub fn table(&mut self, caption: impl Into<String>, header: Vec<String>, rows: Vec<Vec<String>>) {
        self.blocks.push(Block::Table { caption: caption.into(), header, rows });
    }
    /// Appends a figure by the stem of its files, relative to the report folder.
    pub fn figure(&mut self, caption: impl Into<String>, stem: impl Into<PathBuf>) {
        self.blocks.push(Block::Figure { caption: caption.into(), stem: stem.into() });
    }
    /// Appends the contents list (it lists every level-2 and level-3 heading, wherever it is).
    pub fn contents(&mut self) {
        self.blocks.push(Block::Contents);
    }

    /// The anchor of every heading, in order: GitHub's slug of its text, made unique.
    pub fn anchors(&self) -> Vec<String> {
        let mut seen = std::collections::HashMap::<String, usize>::new();
        self.headings()
            .map(|(_, text)| {
                let base = slug(&plain_text(text));
                let n = seen.entry(base.clone()).or_insert(0);
                let id = if *n == 0 { base.clone() } else { format!("{base}-{n}") };
                *n += 1;
                id
            })
            .collect()
    }

    fn headings(&self) -> impl Iterator<Item = (u8, &str)> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Heading(l, t) => Some((*l, t.as_str())),
            _ => None,
        })
    }

    /// Renders Markdown; figures link the PNG and the SVG.
    pub fn to_markdown(&self) -> String {
        let contents = self.contents_markdown();
        self.blocks.iter().map(|b| block_markdown(b, &contents)).collect()
    }

    /// The contents list as Markdown: level-2 headings, level-3 ones nested under them.
    fn contents_markdown(&self) -> String {
        let mut s = String::from("**Contents**\n\n");
        for ((level, text), id) in self.headings().zip(self.anchors()) {
            let indent = match level {
                2 => "",
                3 => "  ",
                _ => continue,
            };
            let _ = writeln!(s, "{indent}- [{}](#{id})", one_line(text));
        }
        s.push('\n');
        s
    }

    /// Renders a self-contained HTML page; PNGs are read from `dir` and embedded.
    pub fn to_html(&self, title: &str, dir: &Path) -> Result<String, RenderError> {
        let mut s = String::new();
        let _ = write!(
            s,
            "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
             <title>{}</title>\n<style>{CSS}</style></head><body>\n",
            escape(title)
        );
        let contents = self.contents_markdown();
        let mut anchors = self.anchors().into_iter();
        for b in &self.blocks {
            match b {
                Block::Heading(..) => {
                    let id = anchors.next().unwrap_or_default();
                    s.push_str(&markdown_html(&block_markdown(b, ""), Some(&id), None));
                }
                Block::Contents => {
                    s.push_str("<nav class=\"contents\">\n");
                    s.push_str(&markdown_html(&contents, None, None));
                    s.push_str("</nav>\n");
                }
                Block::Table { caption, .. } => {
                    s.push_str("<div class=\"table\">\n");
                    let md = table_markdown(b);
                    s.push_str(&markdown_html(&md, None, Some(&inline_html(caption))));
                    s.push_str("</div>\n");
                }
                Block::Figure { caption, stem } => {
                    let png = dir.join(stem.with_extension("png"));
                    let data = base64::engine::general_purpose::STANDARD.encode(read_png(&png)?);
                    let _ = writeln!(
                        s,
                        "<figure><img alt=\"{a}\" src=\"data:image/png;base64,{data}\">\
                         <figcaption>{c}</figcaption></figure>",
                        a = escape(&plain_text(caption)),
                        c = inline_html(caption)
                    );
                }
                Block::Para(_) | Block::List(_) => {
                    s.push_str(&markdown_html(&block_markdown(b, ""), None, None))
                }
            }
        }
        s.push_str("</body></html>\n");
        Ok(s)
    }
}

/// The page's style: prose at a readable width, left-aligned; numeric columns right-aligned by
/// the `style` pulldown-cmark writes from the Markdown alignment row.
const CSS: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1200px;margin:2em auto;\
line-height:1.5;padding:0 1em;color:#222}\
p,li{max-width:52em}h1{font-size:1.7em}h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}\
code{background:#f3f3f3;padding:0 .2em;border-radius:3px;font-size:.92em}\
div.table{overflow-x:auto;margin:1em 0 1.5em}\
table{border-collapse:collapse;font-size:.92em}\
td,th{border:1px solid #bbb;padding:3px 8px;text-align:left;vertical-align:top}\
th{background:#eee}tr:nth-child(even) td{background:#fafafa}\
td[style],th[style]{font-variant-numeric:tabular-nums;white-space:nowrap}\
caption{font-weight:bold;text-align:left;padding:.3em 0;caption-side:top}\
img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0 2em}\
figcaption{font-style:italic;max-width:60em}\
nav.contents{background:#f7f7f7;border:1px solid #ddd;padding:.5em 1.5em;margin:1.5em 0}\
nav.contents ul{margin:.2em 0}";

/// One block as Markdown; `contents` is the contents list's Markdown.
fn block_markdown(b: &Block, contents: &str) -> String {
    match b {
        Block::Heading(l, t) => format!("{} {}\n\n", "#".repeat(usize::from((*l).clamp(1, 6))), one_line(t)),
        Block::Para(t) => format!("{}\n\n", escape_block_start(t)),
        Block::List(items) => {
            let mut s: String = items.iter().map(|i| format!("- {}\n", one_line(i))).collect();
            s.push('\n');
            s
        }
        Block::Table { caption, .. } => format!("**{}**\n\n{}\n", one_line(caption), table_markdown(b)),
        Block::Figure { caption, stem } => format!(
            "![{c}]({})\n\n*{c}* ([SVG]({}))\n\n",
            stem.with_extension("png").display(),
            stem.with_extension("svg").display(),
            c = one_line(caption)
        ),
        Block::Contents => contents.to_string(),
    }
}

/// A table block's header, alignment row and rows as Markdown (without its caption).
fn table_markdown(b: &Block) -> String {
    let Block::Table { header, rows, .. } = b else { return String::new() };
    let cell = |c: &str| one_line(c).replace('|', "\\|");
    let line =
        |cells: &[String]| format!("| {} |\n", cells.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | "));
    let mut s = line(header);
    s.push('|');
    for right in numeric_columns(header.len(), rows) {
        s.push_str(if right { "---:|" } else { "---|" });
    }
    s.push('\n');
    for r in rows {
        s.push_str(&line(r));
    }
    s
}

/// Text on one line (a table cell, a list item and a heading end at a newline).
fn one_line(t: &str) -> String {
    t.split(['\n', '\r']).map(str::trim).filter(|p| !p.is_empty()).collect::<Vec<_>>().join(" ")
}

/// A paragraph whose first characters would start another block (a list item, a heading, a
/// quote, a numbered item) gets them escaped, so that a paragraph stays a paragraph.
fn escape_block_start(t: &str) -> String {
    let trimmed = t.trim_start();
    let digits = trimmed.bytes().take_while(u8::is_ascii_digit).count();
    let numbered = digits > 0 && matches!(trimmed.as_bytes().get(digits), Some(b'.' | b')'));
    let marker = trimmed.starts_with(['-', '+', '*', '#', '>', '=', '|']);
    if numbered {
        format!("{}\\{}", &trimmed[..digits], &trimmed[digits..])
    } else if marker {
        format!("\\{trimmed}")
    } else {
        trimmed.to_string()
    }
}

/// Which of `n` columns are numeric: at least one numeric cell and no cell that is neither
/// numeric nor a placeholder ("", "—", "n/a", …).
fn numeric_columns(n: usize, rows: &[Vec<String>]) -> Vec<bool> {
    (0..n)
        .map(|c| {
            let cells = rows.iter().filter_map(|r| r.get(c)).map(|s| s.trim()).filter(|s| !placeholder(s));
            let mut any = false;
            for cell in cells {
                if !numeric_cell(cell) {
                    return false;
                }
                any = true;
            }
            any
        })
        .collect()
}

/// A cell that stands for a missing value and says nothing about the column's kind.
fn placeholder(s: &str) -> bool {
    matches!(s, "" | "—" | "–" | "-" | "n/a" | "NaN" | "diverged")
}

/// A number, optionally followed by a unit and at most one more short word ("12.5", "−4·10⁵ N",
/// "42 % (42 of 45)", "0.25 N, 1 jumps"): what reads best right-aligned.
pub fn numeric_cell(s: &str) -> bool {
    let mut tokens = s.split_whitespace();
    let Some(first) = tokens.next() else { return false };
    let first = first.trim_end_matches([',', ';', '%']);
    if parse_number(first).is_none() {
        return false;
    }
    tokens.filter(|t| t.chars().any(char::is_alphabetic)).count() <= 2
}

/// Parses a number as the report prints it: ASCII or typographic minus, `1e4`, `4·10⁵`, `10⁻³`.
pub fn parse_number(s: &str) -> Option<f64> {
    let s = s.replace('−', "-");
    let (sign, body) = match s.strip_prefix('-') {
        Some(rest) => (-1.0, rest.to_string()),
        None => (1.0, s.strip_prefix('+').unwrap_or(&s).to_string()),
    };
    if body.starts_with(|c: char| c.is_ascii_digit() || c == '.') {
        if let Ok(v) = body.parse::<f64>() {
            return v.is_finite().then_some(sign * v);
        }
    }
    let (mantissa, power) = match body.split_once('·') {
        Some((m, p)) => (m.parse::<f64>().ok()?, p),
        None => (1.0, body.as_str()),
    };
    let exp = power.strip_prefix("10")?;
    let exp: String = exp.chars().map(superscript_digit).collect::<Option<String>>()?;
    let e: i32 = if exp.is_empty() { 1 } else { exp.parse().ok()? };
    Some(sign * mantissa * 10f64.powi(e))
}

/// The ASCII form of a superscript digit or minus.
fn superscript_digit(c: char) -> Option<char> {
    Some(match c {
        '⁻' => '-',
        '⁰' => '0',
        '¹' => '1',
        '²' => '2',
        '³' => '3',
        '⁴'..='⁹' => char::from_digit(c as u32 - '⁰' as u32, 10)?,
        _ => return None,
    })
}

/// HTML escape of text and attribute values.
fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn parser(md: &str) -> Parser<'_> {
    Parser::new_ext(md, Options::ENABLE_TABLES)
}

/// Raw HTML shown as text: the report's text never becomes markup.
fn no_raw_html(e: Event<'_>) -> Event<'_> {
    match e {
        Event::Html(t) | Event::InlineHtml(t) => Event::Text(t),
        e => e,
    }
}

/// Markdown rendered to HTML: raw HTML as text, the heading (if any) with `id`, the table (if
/// any) with `caption` (HTML) as its first child.
fn markdown_html(md: &str, id: Option<&str>, caption: Option<&str>) -> String {
    let events = parser(md).map(no_raw_html).flat_map(|e| match e {
        Event::Start(Tag::Heading { level, classes, attrs, .. }) if id.is_some() => {
            let id = id.map(|i| CowStr::from(i.to_string()));
            vec![Event::Start(Tag::Heading { level, id, classes, attrs })]
        }
        Event::Start(Tag::Table(a)) if caption.is_some() => vec![
            Event::Start(Tag::Table(a)),
            Event::Html(CowStr::from(format!("<caption>{}</caption>", caption.unwrap_or_default()))),
        ],
        e => vec![e],
    });
    let mut s = String::new();
    pulldown_cmark::html::push_html(&mut s, events);
    s
}

/// Inline Markdown rendered to HTML without its paragraph (captions).
fn inline_html(t: &str) -> String {
    let md = escape_block_start(&one_line(t));
    let events = parser(&md)
        .map(no_raw_html)
        .filter(|e| !matches!(e, Event::Start(Tag::Paragraph) | Event::End(TagEnd::Paragraph)));
    let mut s = String::new();
    pulldown_cmark::html::push_html(&mut s, events);
    s
}

/// The text of inline Markdown without its markup (heading anchors, image alt text).
fn plain_text(t: &str) -> String {
    let md = escape_block_start(&one_line(t));
    parser(&md)
        .filter_map(|e| match e {
            Event::Text(s) | Event::Code(s) | Event::Html(s) | Event::InlineHtml(s) => Some(s.to_string()),
            Event::SoftBreak | Event::HardBreak => Some(" ".into()),
            _ => None,
        })
        .collect()
}

/// A figure's PNG, read whole: a regular file (no symlink followed) of at most
/// [`MAX_FIGURE_BYTES`].
fn read_png(path: &Path) -> Result<Vec<u8>, RenderError> {
    use std::io::Read as _;
    let err = |message: String| RenderError { path: path.to_path_buf(), message };
    let meta = std::fs::symlink_metadata(path).map_err(|e| err(e.to_string()))?;
    if !meta.is_file() {
        return Err(err("not a regular file".into()));
    }
    if meta.len() > MAX_FIGURE_BYTES {
        return Err(err(format!("{} bytes, more than the {MAX_FIGURE_BYTES} a report embeds", meta.len())));
    }
    let mut buf = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FIGURE_BYTES + 1).read_to_end(&mut buf))
        .map_err(|e| err(e.to_string()))?;
    if !buf.starts_with(b"\x89PNG") {
        return Err(err("not a PNG file".into()));
    }
    Ok(buf)
}

#[cfg(test)]
mod tests;
