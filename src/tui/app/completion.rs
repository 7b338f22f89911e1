//! Tab completion of the path typed for `V` (validate on another file): what a shell
//! user's hands expect in a field that takes a file name.
//!
//! The completion itself is a pure function of the text and the folder's entries; only
//! [`entries_of`] reads the folder.

use std::path::Path;

/// The text completed against `entries` (the names in the folder the text names, with a
/// `/` after a folder's): the one match in full, else the matches' common start; and the
/// matches, when there is more than one.
pub fn completed(text: &str, entries: &[String]) -> (String, Vec<String>) {
    let (dir, stem) = match text.rfind('/') {
        Some(i) => text.split_at(i + 1),
        None => ("", text),
    };
    let mut matches: Vec<&String> = entries
        .iter()
        .filter(|e| e.starts_with(stem) && (!e.starts_with('.') || stem.starts_with('.')))
        .collect();
    matches.sort();
    let Some(first) = matches.first() else {
        return (text.to_string(), Vec::new());
    };
    let common = matches.iter().fold(first.to_string(), |common, m| {
        common
            .chars()
            .zip(m.chars())
            .take_while(|(a, b)| a == b)
            .map(|(a, _)| a)
            .collect()
    });
    let others = match matches.len() {
        1 => Vec::new(),
        _ => matches.iter().map(|m| m.to_string()).collect(),
    };
    (format!("{dir}{common}"), others)
}

/// The names in the folder that `text` names (its part up to the last `/`; the current
/// folder if none), a folder's with a `/` after it; none when it cannot be read.
pub fn entries_of(text: &str) -> Vec<String> {
    let dir = match text.rfind('/') {
        Some(0) => Path::new("/"),
        Some(i) => Path::new(&text[..i]),
        None => Path::new("."),
    };
    let Ok(read) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    read.filter_map(Result::ok)
        .take(10_000)
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            match e.file_type().is_ok_and(|t| t.is_dir()) {
                true => format!("{name}/"),
                false => name,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::completed;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn one_match_in_full_several_to_their_common_start() {
        let entries = names(&[
            "DATA_EMPS.mat",
            "DATA_EMPS_PULSES.mat",
            "data/",
            ".hidden.csv",
        ]);
        assert_eq!(
            completed("DA", &entries),
            (
                "DATA_EMPS".into(),
                names(&["DATA_EMPS.mat", "DATA_EMPS_PULSES.mat"])
            )
        );
        assert_eq!(
            completed("DATA_EMPS_", &entries),
            ("DATA_EMPS_PULSES.mat".into(), vec![])
        );
        assert_eq!(
            completed("../shared/da", &entries),
            ("../shared/data/".into(), vec![])
        );
        assert_eq!(completed("x", &entries), ("x".into(), vec![]));
        assert_eq!(completed("", &entries).0, "", "no common start among all");
        assert_eq!(
            completed(".h", &entries).0,
            ".hidden.csv",
            "hidden files when asked for"
        );
    }
}
