//! Text laid out to a width: words wrapped whole, text cut visibly. The panes use these so
//! that nothing is cut silently by the terminal's edge.

/// Words of a message as the terminal can show them: unchanged in Unicode; in ASCII each
/// symbol becomes the word or the characters that mean it, before the text is laid out
/// (σ is `sd`: "3.5 sd on Fc", where the one-cell fallback "3.5 s" reads as seconds).
pub(crate) fn in_charset(text: &str, ascii: bool) -> String {
    if !ascii || text.is_ascii() {
        return text.to_string();
    }
    const WORDS: [(&str, &str); 21] = [
        ("q̇", "qd"),
        ("−", "-"),
        ("↑↓", "up/dn"),
        ("↑", "^"),
        ("↓", "v"),
        ("θ⁰", "theta0"),
        ("σ", "sd"),
        ("θ", "theta"),
        ("Δ", "d"),
        ("±", "+-"),
        ("√", "sqrt"),
        ("≤", "<="),
        ("≥", ">="),
        ("≈", "~"),
        ("–", "-"),
        ("—", "-"),
        ("…", "..."),
        ("·", "*"),
        ("×", "x"),
        ("²", "^2"),
        ("→", "->"),
    ];
    WORDS
        .iter()
        .fold(text.to_string(), |t, (from, to)| t.replace(from, to))
}

/// The arrows that mark a list showing `shown` of `total` rows: `↑` when rows lie above,
/// `↓` when rows lie below (pass the text through [`in_charset`] for ASCII).
pub(crate) fn more_marks(shown: &std::ops::Range<usize>, total: usize) -> &'static str {
    match (shown.start > 0, shown.end < total) {
        (true, true) => "↑↓",
        (true, false) => "↑",
        (false, true) => "↓",
        (false, false) => "",
    }
}

/// `text` in `width` characters, ending in `…` when cut (`.` in ASCII).
pub(crate) fn cut(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return text.to_string();
    }
    let mut out: String = text.chars().take(width.saturating_sub(1)).collect();
    out.push('…');
    out
}

/// The first of `candidates` (longest first) that fits `width` characters; the last one
/// when none does.
pub(crate) fn first_fitting(candidates: Vec<String>, width: usize) -> String {
    let last = candidates.len().saturating_sub(1);
    candidates
        .into_iter()
        .enumerate()
        .find(|(i, c)| c.chars().count() <= width || *i == last)
        .map(|(_, c)| c)
        .unwrap_or_default()
}

/// `text` broken at spaces into lines of at most `width` characters, the lines after the
/// first indented by `indent`; a word longer than a line is cut into pieces.
pub(crate) fn wrap_words(text: &str, width: usize, indent: usize) -> Vec<String> {
    let width = width.max(indent + 1);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    // Characters in `line`, and where its text starts (0 on the first line, then `indent`).
    let (mut len, mut start) = (0, 0);
    for word in text.split(' ') {
        let mut rest: Vec<char> = word.chars().collect();
        loop {
            let sep = usize::from(len > start);
            if len + sep + rest.len() <= width {
                if sep == 1 {
                    line.push(' ');
                }
                line.extend(rest.iter());
                len += sep + rest.len();
                break;
            }
            if len == start {
                // A word longer than a whole line: cut it.
                line.extend(rest.drain(..width - len));
            }
            lines.push(std::mem::replace(&mut line, " ".repeat(indent)));
            (len, start) = (indent, indent);
        }
    }
    if len > start || lines.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::{first_fitting, in_charset, wrap_words};

    #[test]
    fn sigma_is_a_word_in_ascii_and_unicode_stays() {
        assert_eq!(in_charset("3.5 σ on Fc", true), "3.5 sd on Fc");
        assert_eq!(in_charset("θ⁰ ± 2/√N", true), "theta0 +- 2/sqrtN");
        assert_eq!(in_charset("3.5 σ on Fc", false), "3.5 σ on Fc");
    }

    #[test]
    fn the_first_candidate_that_fits_or_the_last() {
        let c = || vec!["a long one".to_string(), "short".to_string()];
        assert_eq!(first_fitting(c(), 10), "a long one");
        assert_eq!(first_fitting(c(), 9), "short");
        assert_eq!(first_fitting(c(), 2), "short");
    }

    #[test]
    fn words_wrap_whole_with_an_indent_and_long_words_are_cut() {
        assert_eq!(
            wrap_words("! one two three four", 9, 2),
            ["! one two", "  three", "  four"]
        );
        assert_eq!(wrap_words("abcdefghij", 4, 1), ["abcd", " efg", " hij"]);
        assert_eq!(wrap_words("short", 40, 2), ["short"]);
        for line in wrap_words(&"word ".repeat(50), 17, 2) {
            assert!(line.chars().count() <= 17, "{line:?}");
        }
    }
}
