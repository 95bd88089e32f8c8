//! A report as a list of blocks, rendered to Markdown (`report.md`, figures as files beside it)
//! and to one self-contained HTML page (`report.html`, figures embedded).

use std::fmt::Write as _;

/// One piece of a report.
#[derive(Clone, Debug)]
pub enum Block {
    Heading(usize, String),
    Paragraph(String),
    /// Header row, then rows; cells are plain text (Markdown inline code/emphasis is kept in
    /// the `.md` and shown literally in the HTML).
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: the PNG file name beside the report, its bytes, and a caption.
    Figure {
        file: String,
        png: Vec<u8>,
        caption: String,
    },
    /// Preformatted text.
    Code(String),
}

/// Markdown.
pub fn markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(s, "{} {text}\n", "#".repeat(*level));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(s, "{text}\n");
            }
            Block::Table(header, rows) => {
                let _ = writeln!(s, "| {} |", header.join(" | "));
                let _ = writeln!(s, "|{}|", vec!["---"; header.len()].join("|"));
                for r in rows {
                    let _ = writeln!(s, "| {} |", r.join(" | "));
                }
                s.push('\n');
            }
            Block::Figure { file, caption, .. } => {
                let _ = writeln!(s, "![{caption}]({file})\n\n*{caption}*\n");
            }
            Block::Code(text) => {
                let _ = writeln!(s, "```\n{text}\n```\n");
            }
        }
    }
    s
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A self-contained HTML page: styles inline, figures as base64 data URIs.
pub fn html(title: &str, blocks: &[Block]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n\
         <style>body{{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1100px;\
         margin:2em auto;padding:0 1em;color:#222}}table{{border-collapse:collapse;margin:1em 0;\
         font-size:0.9em}}th,td{{border:1px solid #bbb;padding:0.3em 0.6em;text-align:left}}\
         th{{background:#eef}}img{{max-width:100%}}figcaption{{font-style:italic;color:#555}}\
         pre{{background:#f6f6f6;padding:0.8em;overflow-x:auto}}</style></head><body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(s, "<h{level}>{}</h{level}>", escape(text));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(s, "<p>{}</p>", escape(text));
            }
            Block::Table(header, rows) => {
                s.push_str("<table><tr>");
                for h in header {
                    let _ = write!(s, "<th>{}</th>", escape(h));
                }
                s.push_str("</tr>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        let _ = write!(s, "<td>{}</td>", escape(c));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</table>\n");
            }
            Block::Figure { png, caption, .. } => {
                let _ = writeln!(
                    s,
                    "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{1}\">\
                     <figcaption>{0}</figcaption></figure>",
                    escape(caption),
                    base64(png)
                );
            }
            Block::Code(text) => {
                let _ = writeln!(s, "<pre>{}</pre>", escape(text));
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// Standard base64 (RFC 4648) with padding.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn html_escapes_and_embeds() {
        let blocks = vec![
            Block::Heading(1, "a < b".into()),
            Block::Table(vec!["x".into()], vec![vec!["&".into()]]),
            Block::Figure {
                file: "f.png".into(),
                png: b"foo".to_vec(),
                caption: "c".into(),
            },
        ];
        let h = html("t", &blocks);
        assert!(h.contains("<h1>a &lt; b</h1>") && h.contains("<td>&amp;</td>"));
        assert!(h.contains("data:image/png;base64,Zm9v"));
        let m = markdown(&blocks);
        assert!(m.contains("# a < b") && m.contains("| & |") && m.contains("(f.png)"));
    }
}
