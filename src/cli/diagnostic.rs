//! Input errors shown on a terminal with the offending line, the span marked, and a hint where
//! one is obvious (miette). Elsewhere (files, pipes, tests, scripts) the plain first line
//! `file:line:col: message` is all that is printed; see [`super::report_error`].

use crate::error::{Error, SourcePos};
use crate::text::edit_distance;
use miette::{Diagnostic, LabeledSpan, NamedSource, SourceSpan};
use std::fmt;

/// An input error with its source text, ready for miette.
#[derive(Debug)]
pub struct InputDiagnostic {
    message: String,
    help: Option<String>,
    source: NamedSource<String>,
    span: SourceSpan,
    label: Option<String>,
}

impl fmt::Display for InputDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for InputDiagnostic {}

impl Diagnostic for InputDiagnostic {
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h.as_str()) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(LabeledSpan::new_with_span(
            self.label.clone(),
            self.span,
        ))))
    }
}

impl InputDiagnostic {
    /// The diagnostic of an input error whose file can be read at its position; None otherwise.
    pub fn of(e: &Error) -> Option<InputDiagnostic> {
        let Error::Input {
            pos: Some(pos),
            message,
        } = e
        else {
            return None;
        };
        let text = std::fs::read_to_string(&pos.file).ok()?;
        let offset = byte_offset(&text, pos)?;
        let len = token_len(&text[offset..]);
        let (message, help) = split_help(message);
        // The label under the span: the statement without the `path.to.value`: prefix.
        let short = match message.strip_prefix('`').and_then(|m| m.split_once("`: ")) {
            Some((_, rest)) => rest,
            None => message.as_str(),
        };
        let label = (short.chars().count() <= 60).then(|| short.to_string());
        Some(InputDiagnostic {
            message,
            help,
            source: NamedSource::new(pos.file.display().to_string(), text),
            span: SourceSpan::new(offset.into(), len),
            label,
        })
    }

    /// The graphical rendering, without colours, `width` columns wide.
    #[cfg(test)]
    pub fn render_plain(&self, width: usize) -> String {
        let mut out = String::new();
        let _ =
            miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                .with_width(width)
                .render_report(&mut out, self);
        out
    }

    /// The rendering for this terminal (width, colours and unicode as it supports; NO_COLOR is
    /// honoured).
    pub fn render_terminal(&self) -> String {
        struct Shown<'a>(&'a InputDiagnostic, miette::MietteHandler);
        impl fmt::Debug for Shown<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                miette::ReportHandler::debug(&self.1, self.0, f)
            }
        }
        let handler = miette::MietteHandlerOpts::new().build();
        format!("{:?}", Shown(self, handler))
    }
}

/// Byte offset of a 1-based line and character column.
fn byte_offset(text: &str, pos: &SourcePos) -> Option<usize> {
    let line = pos.line.max(1) as usize;
    let start: usize = text
        .split_inclusive('\n')
        .take(line - 1)
        .map(str::len)
        .sum();
    if start > text.len() {
        return None;
    }
    let rest = &text[start..];
    let line_text = rest.split('\n').next().unwrap_or("");
    let col = pos.col.max(1) as usize - 1;
    let within = line_text
        .char_indices()
        .nth(col)
        .map_or(line_text.len(), |(i, _)| i);
    Some(start + within)
}

/// Length in bytes of the token that starts `rest`: a quoted string, an XML tag name, an
/// attribute with its value, a number or a word; one character otherwise (an object, an array).
fn token_len(rest: &str) -> usize {
    let mut chars = rest.char_indices();
    let Some((_, first)) = chars.next() else {
        return 0;
    };
    let word = |c: char| c.is_alphanumeric() || "_:.-+".contains(c);
    match first {
        '"' | '\'' => {
            let mut escaped = false;
            for (i, c) in chars {
                if c == first && !escaped {
                    return i + c.len_utf8();
                }
                if c == '\n' {
                    return i;
                }
                escaped = c == '\\' && !escaped;
            }
            rest.len()
        }
        '<' => {
            1 + rest[1..]
                .find(|c: char| !(word(c) || c == '/' || c == '?' || c == '!'))
                .unwrap_or(rest.len() - 1)
        }
        c if word(c) => {
            let end = rest.find(|c: char| !word(c)).unwrap_or(rest.len());
            // An XML attribute: include `="value"`.
            let after = &rest[end..];
            if let Some(value) = after.strip_prefix('=') {
                if value.starts_with(['"', '\'']) {
                    return end + 1 + token_len(value);
                }
            }
            end
        }
        c => c.len_utf8(),
    }
}

/// The candidate closest to `word`, if it is an obvious fix (a typo of at most two edits, or a
/// name that `word` begins).
fn closest<'a>(word: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(word, c);
        let d = if d > 2 && c.starts_with(word) && word.len() >= 3 {
            2
        } else {
            d
        };
        if d <= 2 && d < c.len() && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// The first `…` quoted word after `prefix` in `message`.
fn quoted_after<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    let rest = &message[message.find(prefix)? + prefix.len()..];
    let rest = rest.strip_prefix(['`', '\''])?;
    Some(&rest[..rest.find(['`', '\''])?])
}

/// Splits a message into the statement and a hint: a "did you mean", the list of accepted values,
/// or the advice after the last `; ` (use, add, omit, ...).
pub fn split_help(message: &str) -> (String, Option<String>) {
    let mut main = message.to_string();
    let mut help: Vec<String> = Vec::new();
    // "(did you mean `x`?)" written by the readers.
    if let Some(start) = main.find(" (did you mean ") {
        if let Some(len) = main[start..].find("?)") {
            help.push(main[start + 2..start + len + 1].to_string());
            main.replace_range(start..start + len + 2, "");
        }
    }
    // "(the mechanism has: a, b, c)": the list, and the obvious fix if there is one.
    if let Some(start) = main.find(" (the mechanism has: ") {
        if let Some(len) = main[start..].find(')') {
            let list = main[start + 21..start + len].to_string();
            let wrong = quoted_after(&main, "unknown joint ")
                .or_else(|| quoted_after(&main, "unknown link "));
            if let Some(fix) = wrong.and_then(|w| closest(w, list.split(", "))) {
                help.push(format!("did you mean `{fix}`?"));
            }
            help.push(format!("the mechanism has: {list}"));
            main.replace_range(start..start + len + 1, "");
        }
    }
    // An unknown unit: the nearest known one.
    if let Some(unit) = quoted_after(&main, "unknown unit ") {
        const UNITS: [&str; 15] = [
            "rad", "deg", "rev", "m", "cm", "mm", "rad/s", "deg/s", "rpm", "rev/s", "m/s", "cm/s",
            "mm/s", "s", "ms",
        ];
        if let Some(fix) = closest(unit, UNITS.into_iter()) {
            help.insert(0, format!("did you mean `{fix}`?"));
        }
    }
    // Advice after the last "; " or ": expected".
    const ADVICE: [&str; 12] = [
        "use ",
        "add ",
        "omit ",
        "set ",
        "make ",
        "close ",
        "give ",
        "drive ",
        "try ",
        "the accepted ",
        "name ",
        "expected ",
    ];
    let cut = main
        .rfind("; ")
        .map(|i| (i, 2))
        .filter(|&(i, n)| ADVICE.iter().any(|a| main[i + n..].starts_with(a)))
        .or_else(|| main.rfind(": expected ").map(|i| (i, 2)));
    if let Some((i, n)) = cut {
        help.push(main[i + n..].to_string());
        main.truncate(i);
    }
    let help = (!help.is_empty()).then(|| {
        let sentences: Vec<String> = help
            .iter()
            .map(|h| {
                let mut h = h.clone();
                if let Some(first) = h.get(..1) {
                    h.replace_range(..1, &first.to_uppercase());
                }
                if !h.ends_with(['?', '.']) {
                    h.push('.');
                }
                h
            })
            .collect();
        sentences.join(" ")
    });
    (main, help)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn hints_come_out_of_the_messages() {
        let (m, h) = split_help("unknown key `forse` in `loads[0]` (did you mean `force`?); the accepted keys are: link, point, force");
        assert_eq!(m, "unknown key `forse` in `loads[0]`");
        assert_eq!(
            h.as_deref(),
            Some("Did you mean `force`? The accepted keys are: link, point, force.")
        );
        let (m, h) =
            split_help("unknown joint `crank` (the mechanism has: crank_joint, crank_pin, slider)");
        assert_eq!(m, "unknown joint `crank`");
        assert_eq!(
            h.as_deref(),
            Some("Did you mean `crank_joint`? The mechanism has: crank_joint, crank_pin, slider.")
        );
        let (m, h) = split_help(
            "`drive.speed`: unknown unit `rpmm` in `2000rpmm`; use one of rad, deg, rpm",
        );
        assert_eq!(m, "`drive.speed`: unknown unit `rpmm` in `2000rpmm`");
        assert_eq!(
            h.as_deref(),
            Some("Did you mean `rpm`? Use one of rad, deg, rpm.")
        );
        let (m, h) = split_help("mu must not be negative, got -1");
        assert_eq!((m.as_str(), h), ("mu must not be negative, got -1", None));
        let (m, h) =
            split_help("unknown attribute 'radius' of <tribo:friction>: expected mu, pin_radius");
        assert_eq!(m, "unknown attribute 'radius' of <tribo:friction>");
        assert_eq!(h.as_deref(), Some("Expected mu, pin_radius."));
    }

    #[test]
    fn spans_cover_the_token() {
        assert_eq!(token_len("\"2000rpmm\",\n"), 10);
        assert_eq!(token_len("mu=\"-1\"/>"), 7);
        assert_eq!(token_len("<inertia ixx=\"1\"/>"), 8);
        assert_eq!(token_len("{\"a\": 1}"), 1);
        assert_eq!(token_len("72}"), 2);
    }

    #[test]
    fn the_source_line_is_shown_with_the_span_and_the_hint() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.json");
        let mut f = std::fs::File::create(&path).unwrap();
        write!(
            f,
            "{{\n  \"drive\": {{\"joint\": \"crank_joint\", \"speed\": \"2000rpmm\"}}\n}}\n"
        )
        .unwrap();
        let e = Error::input_at(
            SourcePos::new(&path, 2, 46),
            "`drive.speed`: unknown unit `rpmm` in `2000rpmm`; use one of rad, rpm",
        );
        let d = InputDiagnostic::of(&e).expect("the file is readable");
        let out = d.render_plain(100);
        assert!(out.contains("\"speed\": \"2000rpmm\""), "{out}");
        assert!(out.contains("s.json:2:46"), "{out}");
        // The ten characters of "2000rpmm" underlined, under them.
        let line = out
            .lines()
            .position(|l| l.contains("\"speed\": \"2000rpmm\""))
            .unwrap();
        let (text, marks) = (
            out.lines().nth(line).unwrap(),
            out.lines().nth(line + 1).unwrap(),
        );
        let at = text.find("\"2000rpmm\"").unwrap();
        let under: String = marks
            .chars()
            .skip(text[..at].chars().count())
            .take(10)
            .collect();
        assert_eq!(under, "─────┬────", "the span is marked:\n{out}");
        assert!(
            out.contains("╰── unknown unit `rpmm` in `2000rpmm`"),
            "{out}"
        );
        assert!(
            out.contains("help: Did you mean `rpm`? Use one of rad, rpm."),
            "{out}"
        );
        // No position, or an unreadable file: no diagnostic (the plain line is printed).
        assert!(InputDiagnostic::of(&Error::input("--tol 2: bad")).is_none());
        let gone = Error::input_at(SourcePos::new(dir.path().join("no.json"), 1, 1), "x");
        assert!(InputDiagnostic::of(&gone).is_none());
    }
}
