//! `report.html`: figures, a summary table and the check table, in one file that
//! opens offline in a browser (figures are sibling SVG files).

use std::fmt::Write as _;

use crate::check::Check;

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A simple HTML report builder.
#[derive(Debug, Default)]
pub struct Report {
    body: String,
}

impl Report {
    /// A report titled `title`, with an introductory paragraph.
    pub fn new(title: &str, intro: &str) -> Self {
        let mut r = Self::default();
        let _ = write!(r.body, "<h1>{}</h1><p>{}</p>", escape(title), escape(intro));
        r
    }

    /// A section heading.
    pub fn heading(&mut self, text: &str) {
        let _ = write!(self.body, "<h2>{}</h2>", escape(text));
    }

    /// A paragraph.
    pub fn paragraph(&mut self, text: &str) {
        let _ = write!(self.body, "<p>{}</p>", escape(text));
    }

    /// The check table.
    pub fn checks(&mut self, checks: &[Check]) {
        self.body
            .push_str("<table><tr><th>finding</th><th>verdict</th><th>figures</th></tr>");
        for c in checks {
            let (cls, word) = if c.pass {
                ("pass", "PASS")
            } else {
                ("fail", "FAIL")
            };
            let _ = write!(
                self.body,
                "<tr><td>{}</td><td class=\"{cls}\">{word}</td><td>{}</td></tr>",
                escape(&c.name),
                escape(&c.detail)
            );
        }
        self.body.push_str("</table>");
    }

    /// A figure from a sibling SVG file.
    pub fn figure(&mut self, file: &str, caption: &str) {
        let _ = write!(
            self.body,
            "<figure><img src=\"{f}\" alt=\"{c}\"><figcaption>{c}</figcaption></figure>",
            f = escape(file),
            c = escape(caption)
        );
    }

    /// A table with a header row.
    pub fn table(&mut self, header: &[String], rows: &[Vec<String>]) {
        self.body.push_str("<table><tr>");
        for h in header {
            let _ = write!(self.body, "<th>{}</th>", escape(h));
        }
        self.body.push_str("</tr>");
        for row in rows {
            self.body.push_str("<tr>");
            for cell in row {
                let _ = write!(self.body, "<td>{}</td>", escape(cell));
            }
            self.body.push_str("</tr>");
        }
        self.body.push_str("</table>");
    }

    /// The finished HTML document.
    pub fn html(&self) -> String {
        format!(
            "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>abp report</title><style>\
             body{{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;font-size:13px}}\
             .pass{{background:#d4f7d4}}.fail{{background:#f7d4d4}}figure{{margin:1.5em 0}}img{{max-width:100%}}\
             figcaption{{font-size:13px;color:#555}}</style></head><body>{}</body></html>",
            self.body
        )
    }
}
