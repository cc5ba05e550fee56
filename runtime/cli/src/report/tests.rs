use super::*;

/// A report with one of every block.
fn sample() -> Report {
    let mut r = Report::default();
    r.heading(1, "Study");
    r.contents();
    r.heading(2, "Results: `faac` against AAC");
    r.para("uses `faac` and **bold**; <script>alert(1)</script> & a <b>tag</b>");
    r.list(["first **item**", "second item"]);
    r.heading(3, "Details");
    r.table(
        "T <i>",
        vec!["claim".into(), "value (N)".into(), "verdict".into()],
        vec![
            vec!["FAAC has the lowest STD".into(), "2.76".into(), "holds".into()],
            vec!["a | pipe".into(), "−4·10⁵".into(), "—".into()],
            vec!["third".into(), "n/a".into(), "fails".into()],
        ],
    );
    r.heading(2, "Results: `faac` against AAC");
    r
}

#[test]
fn markdown_lists_tables_with_alignment_and_contents() {
    let md = sample().to_markdown();
    assert!(md.contains("# Study\n"));
    assert!(md.contains("- first **item**\n- second item\n"), "{md}");
    assert!(
        md.contains(
            "| claim | value (N) | verdict |\n|---|---:|---|\n| FAAC has the lowest STD | 2.76 | holds |"
        ),
        "{md}"
    );
    assert!(md.contains("| a \\| pipe |"), "a pipe in a cell is escaped: {md}");
    assert!(
        md.contains("- [Results: `faac` against AAC](#results-faac-against-aac)\n  - [Details](#details)\n")
    );
    assert!(md.contains("](#results-faac-against-aac-1)"), "a repeated heading gets its own anchor");
}

#[test]
fn html_renders_lists_as_lists_and_aligns_only_numbers() {
    let html = sample().to_html("x", Path::new(".")).unwrap();
    assert!(
        html.contains("<ul>\n<li>first <strong>item</strong></li>\n<li>second item</li>\n</ul>"),
        "{html}"
    );
    assert!(!html.contains("<p>- "), "no list item as a paragraph");
    // The prose column is left-aligned (no style), the numeric one right-aligned.
    assert!(
        html.contains(
            "<td>FAAC has the lowest STD</td><td style=\"text-align: right\">2.76</td><td>holds</td>"
        ),
        "{html}"
    );
    assert!(html.contains("<th style=\"text-align: right\">value (N)</th>"));
    assert!(html.contains("<table><caption>T &lt;i&gt;</caption>"), "{html}");
    assert!(!html.contains("text-align:right}"), "no style right-aligns every cell");
}

#[test]
fn html_headings_carry_the_contents_anchors() {
    let html = sample().to_html("x", Path::new(".")).unwrap();
    assert!(
        html.contains("<h2 id=\"results-faac-against-aac\">Results: <code>faac</code> against AAC</h2>"),
        "{html}"
    );
    assert!(html.contains("<h2 id=\"results-faac-against-aac-1\">"));
    assert!(html.contains("<h3 id=\"details\">Details</h3>"));
    assert!(
        html.contains("<nav class=\"contents\">") && html.contains("<a href=\"#details\">Details</a>"),
        "{html}"
    );
}

#[test]
fn html_escapes_raw_html() {
    let html = sample().to_html("<title>", Path::new(".")).unwrap();
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt; &amp; a &lt;b&gt;tag&lt;/b&gt;"), "{html}");
    assert!(!html.contains("<script") && !html.contains("<b>tag"));
    assert!(html.contains("<title>&lt;title&gt;</title>"));
}

#[test]
fn html_embeds_figures_and_refuses_what_is_not_a_png() {
    let dir = std::env::temp_dir().join(format!("faac-report-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("plots")).unwrap();
    let png = b"\x89PNG\r\n\x1a\nnot really an image".to_vec();
    std::fs::write(dir.join("plots/f.png"), &png).unwrap();
    let mut r = Report::default();
    r.figure("Force `F` over time", "plots/f");
    let html = r.to_html("x", &dir).unwrap();
    let data = base64::engine::general_purpose::STANDARD.encode(&png);
    assert!(
        html.contains(&format!("<img alt=\"Force F over time\" src=\"data:image/png;base64,{data}\">")),
        "{html}"
    );
    assert!(html.contains("<figcaption>Force <code>F</code> over time</figcaption>"));
    assert!(r.to_markdown().contains("![Force `F` over time](plots/f.png)"));
    std::fs::write(dir.join("plots/f.png"), b"GIF89a").unwrap();
    let e = r.to_html("x", &dir).unwrap_err();
    assert!(e.to_string().contains("not a PNG"), "{e}");
    r.figure("missing", "plots/none");
    std::fs::write(dir.join("plots/f.png"), &png).unwrap();
    assert!(r.to_html("x", &dir).unwrap_err().to_string().contains("plots/none.png"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn paragraphs_stay_paragraphs() {
    let mut r = Report::default();
    r.para("- not a list");
    r.para("1. not a numbered item");
    r.para("# not a heading");
    let html = r.to_html("x", Path::new(".")).unwrap();
    assert_eq!(html.matches("<p>").count(), 3, "{html}");
    assert!(html.contains("<p>- not a list</p>") && html.contains("<p>1. not a numbered item</p>"));
}

#[test]
fn numbers_as_the_report_prints_them() {
    assert_eq!(parse_number("−4·10⁵"), Some(-4e5));
    assert_eq!(parse_number("10⁻³"), Some(1e-3));
    assert_eq!(parse_number("1e4"), Some(1e4));
    assert_eq!(parse_number("2.5·10¹²"), Some(2.5e12));
    assert_eq!(parse_number("holds"), None);
    assert_eq!(parse_number("1.000–2.000"), None);
    assert!(numeric_cell("12.5") && numeric_cell("42 % (42 of 45)") && numeric_cell("0.25 N, 1 jumps"));
    assert!(!numeric_cell("20 N from t = 0") && !numeric_cell("FAAC wins") && !numeric_cell("[1, 2]"));
}
