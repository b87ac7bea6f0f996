//! HTML shared by every page regpipe writes (the run report, an ensemble's `index.html`
//! and `regpipe diff --format html`): the report's stylesheet, which each page inlines so
//! that it stands alone, and the escaping of text that comes from input files.

/// The report's stylesheet (screen and print), inlined by every page.
pub const REPORT_CSS: &str = include_str!("html/report.css");

/// `text` safe inside an element or a quoted attribute.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("<script>alert('x')</script> & \""), "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;");
    }
}
