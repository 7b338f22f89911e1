//! What the small text grammars share (a model's terms, a control law): splitting a text
//! at a separator outside parentheses.

/// The parts of `text` between the `separator`s that stand outside parentheses (a `+` in
/// `1e+3` inside `ripple(period = 1e+3)`, a `,` inside `filtered(hz = 50)`, are not), with
/// parentheses nested at most one deep; an unbalanced or deeper text is refused.
pub fn split_top_level(text: &str, separator: char) -> Result<Vec<&str>, String> {
    let (mut parts, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (i, c) in text.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            c if c == separator && depth == 0 => {
                parts.push(&text[start..i]);
                start = i + c.len_utf8();
            }
            _ => {}
        }
        if !(0..=1).contains(&depth) {
            return Err(format!("unbalanced parentheses in `{text}`"));
        }
    }
    if depth != 0 {
        return Err(format!("unbalanced parentheses in `{text}`"));
    }
    parts.push(&text[start..]);
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separators_inside_parentheses_do_not_split() {
        assert_eq!(
            split_top_level("a + b(x = 1e+3) + c", '+').unwrap(),
            ["a ", " b(x = 1e+3) ", " c"]
        );
        assert!(split_top_level("a(b", '+').is_err());
        assert!(split_top_level("a((b))", '+').is_err());
    }
}
