//! A small SVG writer: elements with attributes, properly escaped text, compact numbers.
//!
//! Hand-written rather than a plotting backend so that every figure is plain, deterministic,
//! dependency-free SVG whose structure the tests can inspect element by element.

use std::fmt::Write as _;

/// Escapes text for XML character data and attribute values.
///
/// The five XML special characters become entities. Characters that XML 1.0 cannot carry at
/// all (C0 controls other than tab, newline and carriage return) cannot be represented in the
/// document and are replaced by U+FFFD so that the output is always well formed.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Formats a coordinate with at most two decimals and no trailing zeros (`12.5`, `-3`, `0.25`).
///
/// Non-finite values are written as `0`: callers check finiteness before drawing, this only
/// keeps a slip from producing an unparsable document.
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".to_owned();
    }
    let mut s = format!("{:.2}", v);
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".to_owned() } else { s }
}

/// A value that can be written as an attribute.
pub trait AttrValue {
    fn to_attr(&self) -> String;
}

impl AttrValue for f64 {
    fn to_attr(&self) -> String {
        num(*self)
    }
}

impl AttrValue for &str {
    fn to_attr(&self) -> String {
        escape(self)
    }
}

impl AttrValue for String {
    fn to_attr(&self) -> String {
        escape(self)
    }
}

impl AttrValue for usize {
    fn to_attr(&self) -> String {
        self.to_string()
    }
}

/// An element under construction: a name and its attributes.
#[derive(Debug, Clone)]
pub struct El {
    name: &'static str,
    attrs: String,
}

impl El {
    pub fn new(name: &'static str) -> Self {
        El {
            name,
            attrs: String::new(),
        }
    }

    /// Adds an attribute; the value is escaped (text) or formatted (numbers).
    pub fn a(mut self, key: &str, value: impl AttrValue) -> Self {
        let _ = write!(self.attrs, " {}=\"{}\"", key, value.to_attr());
        self
    }

    /// Adds an attribute only when `value` is `Some`.
    pub fn a_opt(self, key: &str, value: Option<impl AttrValue>) -> Self {
        match value {
            Some(v) => self.a(key, v),
            None => self,
        }
    }
}

/// Builds `points="x,y x,y ..."` for polylines and polygons.
pub fn points(pts: &[(f64, f64)]) -> String {
    let mut s = String::new();
    for (i, (x, y)) in pts.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", num(*x), num(*y));
    }
    s
}

/// The document being written. Open elements are tracked so that `finish` always closes them.
#[derive(Debug)]
pub struct Svg {
    buf: String,
    open: Vec<&'static str>,
}

impl Svg {
    /// Starts a document of `width` x `height` user units (pixels at 100 % zoom).
    pub fn new(width: f64, height: f64) -> Self {
        let mut buf = String::with_capacity(64 * 1024);
        let _ = writeln!(
            buf,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Verdana, Arial, sans-serif\">",
            w = num(width),
            h = num(height)
        );
        Svg {
            buf,
            open: vec!["svg"],
        }
    }

    /// Writes `<name attrs/>`.
    pub fn empty(&mut self, el: El) {
        let _ = writeln!(self.buf, "<{}{}/>", el.name, el.attrs);
    }

    /// Writes `<name attrs>` and keeps the element open until `end`.
    pub fn start(&mut self, el: El) {
        let _ = writeln!(self.buf, "<{}{}>", el.name, el.attrs);
        self.open.push(el.name);
    }

    /// Closes the innermost open element.
    pub fn end(&mut self) {
        if self.open.len() > 1 {
            let name = self.open.pop().unwrap_or("g");
            let _ = writeln!(self.buf, "</{}>", name);
        }
    }

    /// Writes an element holding escaped text, e.g. `<text ...>a &lt; b</text>` or `<title>`.
    pub fn text_el(&mut self, el: El, content: &str) {
        let _ = writeln!(
            self.buf,
            "<{}{}>{}</{}>",
            el.name,
            el.attrs,
            escape(content),
            el.name
        );
    }

    /// Closes everything still open and returns the document.
    pub fn finish(mut self) -> String {
        while let Some(name) = self.open.pop() {
            let _ = writeln!(self.buf, "</{}>", name);
        }
        self.buf
    }
}

/// Approximate advance width of `text` at `font_size` in a DejaVu/Verdana-like sans font.
///
/// Used only for layout (legend boxes, label spacing); generous so that boxes never clip.
pub fn text_width(text: &str, font_size: f64) -> f64 {
    let em: f64 = text
        .chars()
        .map(|c| match c {
            'i' | 'l' | 'j' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' => 0.32,
            'f' | 't' | 'r' | '(' | ')' | ' ' | '-' | '[' | ']' => 0.42,
            'm' | 'w' | 'M' | 'W' | '%' => 0.9,
            c if c.is_ascii_uppercase() => 0.7,
            c if c.is_ascii_digit() => 0.62,
            _ => 0.6,
        })
        .sum();
    em * font_size
}

/// Breaks `text` into lines of at most `max_width` pixels at `font_size` (by the estimate of
/// [`text_width`]), at spaces; a single word wider than the limit gets a line of its own.
pub fn wrap_words(text: &str, max_width: f64, font_size: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(last) if text_width(&format!("{last} {word}"), font_size) <= max_width => {
                last.push(' ');
                last.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(12.0), "12");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(1.23456), "1.23");
        assert_eq!(num(f64::NAN), "0");
    }

    #[test]
    fn escaping_covers_specials_and_controls() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
        assert_eq!(escape("x\u{1}y"), "x\u{FFFD}y");
    }

    #[test]
    fn wrapping_keeps_every_word_within_the_width() {
        let text = "the solver stopped (iteration limit); limiting factors: the right orthosis";
        let lines = wrap_words(text, 120.0, 12.0);
        assert!(lines.len() > 1);
        assert_eq!(lines.join(" "), text);
        assert!(
            lines
                .iter()
                .all(|l| text_width(l, 12.0) <= 120.0 || !l.contains(' '))
        );
    }

    #[test]
    fn finish_closes_open_elements() {
        let mut s = Svg::new(10.0, 10.0);
        s.start(El::new("g"));
        s.empty(El::new("rect").a("width", 1.0));
        let out = s.finish();
        assert!(out.trim_end().ends_with("</g>\n</svg>") || out.trim_end().ends_with("</svg>"));
        assert_eq!(out.matches("<g").count(), out.matches("</g>").count());
    }
}
