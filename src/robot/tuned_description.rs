//! A robot description with the gains and cut-offs tuned in the interface written in.
//!
//! Why: the interface tunes each joint's `kp`, `kv` and own cut-offs (`fq`, `fp`), and the
//! user wants them in a file `--robot` reads, not only as lines to paste. The user's own
//! description is never rewritten: the tuned one is a new file beside it (so that its
//! relative URDF path still holds), the original's text with only those keys of the tuned
//! joints changed, its comments and order kept, and a first line that marks it as written
//! by idim (a file of that name without the mark is not overwritten).

use std::path::{Path, PathBuf};

use toml_edit::{DocumentMut, Item, Table, value};

/// The first line of a tuned description: what wrote it.
pub const TUNED_MARK: &str = "# written by idim's robot interface";

/// How the notes after the mark start (the lines a retuning replaces).
const NOTE: &str = "# idim: ";

/// One joint's tuned values: the gains, and its own cut-offs (None: the shared one).
#[derive(Debug, Clone, PartialEq)]
pub struct JointTuning {
    pub joint: String,
    pub kp: f64,
    pub kv: f64,
    pub fq: Option<f64>,
    pub fp: Option<f64>,
}

/// Where the tuned copy of the description at `path` goes: `NAME.tuned.toml` beside it
/// (`NAME.tuned.toml` itself maps to itself, so tuning a tuned file keeps one file).
pub fn tuned_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(|| "robot".into(), |s| s.to_string_lossy().into_owned());
    let stem = stem.strip_suffix(".tuned").unwrap_or(&stem);
    path.with_file_name(format!("{stem}.tuned.toml"))
}

/// The description `original` (the text of the file named `source`) with each of `joints`
/// set under its `[joints.NAME]` table (made when missing; a cut-off of None removes the
/// joint's own key), `notes` as comment lines after the mark; an error says where the
/// original does not parse or has no table where one is expected.
pub fn tuned_description_text(
    original: &str,
    source: &str,
    joints: &[JointTuning],
    notes: &[String],
) -> Result<String, String> {
    let body = strip_mark(original);
    let mut doc: DocumentMut = body
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("{source}: {}", e.message()))?;
    let tables = table_under(&mut doc, "joints")
        .ok_or_else(|| format!("{source}: `joints` is not a table"))?;
    tables.set_implicit(true);
    for j in joints {
        let table = table_under(tables, &j.joint)
            .ok_or_else(|| format!("{source}: `joints.{}` is not a table", j.joint))?;
        table["kp"] = value(j.kp);
        table["kv"] = value(j.kv);
        for (key, cut) in [("fq", j.fq), ("fp", j.fp)] {
            match cut {
                Some(hz) => table[key] = value(hz),
                None => {
                    table.remove(key);
                }
            }
        }
    }
    let mut text = format!(
        "{TUNED_MARK} from {}\n",
        crate::error::control_escaped(source)
    );
    for note in notes {
        text.push_str(&format!("{NOTE}{}\n", crate::error::control_escaped(note)));
    }
    text.push_str(&doc.to_string());
    Ok(text)
}

/// The table under `key` in `parent`, made when missing, and an inline table (`joints =
/// { elbow = { … } }`) made a table of its own; None when `key` holds another value.
fn table_under<'a>(parent: &'a mut Table, key: &str) -> Option<&'a mut Table> {
    let item = parent
        .entry(key)
        .or_insert_with(|| Item::Table(Table::new()));
    if item.is_inline_table() {
        *item = match std::mem::take(item).into_table() {
            Ok(table) => Item::Table(table),
            Err(item) => item,
        };
    }
    item.as_table_mut()
}

/// `text` without the mark and the notes a tuned description starts with, so that tuning a
/// tuned file does not stack them (the user's own comments stay).
fn strip_mark(text: &str) -> &str {
    let mut rest = text;
    while rest.starts_with(TUNED_MARK) || rest.starts_with(NOTE) {
        rest = rest.split_once('\n').map_or("", |(_, after)| after);
    }
    rest
}

/// Writes the tuned copy of the description at `source` ([`tuned_path`]: the original's
/// text with `joints` set, `notes` after the mark) and returns its path; refused, with the
/// reason, when that file exists and idim did not write it, or is the data at `data` or the
/// user's own description (a tuned description given as the source is idim's, and is
/// rewritten).
pub fn write_tuned_description(
    source: &Path,
    data: &Path,
    joints: &[JointTuning],
    notes: &[String],
) -> Result<PathBuf, String> {
    let target = tuned_path(source);
    let original = crate::input::read_regular_text(source, crate::input::MAX_TEXT_BYTES)
        .map_err(|e| format!("{}: {e}", source.display()))?;
    let name = source.file_name().map_or_else(
        || source.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let text = tuned_description_text(&original, &name, joints, notes)?;
    if !may_write_tuned(&target) {
        return Err(format!(
            "{} exists and idim did not write it: not overwritten",
            target.display()
        ));
    }
    let inputs = match original.starts_with(TUNED_MARK) {
        true => vec![data],
        false => vec![data, source],
    };
    crate::output::check_not_an_input(&target, &inputs)
        .and_then(|()| crate::output::write_atomically(&target, text.as_bytes()))
        .map_err(|e| format!("{}: {e}", target.display()))?;
    Ok(target)
}

/// Whether the file at `path` may be written with a tuned description: absent, or one
/// idim wrote (its first line is the mark).
pub fn may_write_tuned(path: &Path) -> bool {
    match crate::input::read_regular_text(path, crate::input::MAX_TEXT_BYTES) {
        Ok(text) => text.starts_with(TUNED_MARK),
        Err(e) => e.kind() == std::io::ErrorKind::NotFound,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORIGINAL: &str = "# my arm\nurdf = \"arm.urdf\"\n\n[defaults]\nkp = 40.0 # shared\n\n[joints.elbow]\nkv = 4.0\nfq = 30.0\n";

    fn elbow(fq: Option<f64>, fp: Option<f64>) -> JointTuning {
        JointTuning {
            joint: "elbow".into(),
            kp: 44.000000000000014,
            kv: 4.4,
            fq,
            fp,
        }
    }

    /// The tuned keys are set, a cut-off back at the shared one is removed, the comments
    /// and the other keys stay, and the values read back to the bit.
    #[test]
    fn the_tuned_joints_keys_are_set_and_the_rest_kept() {
        let text = tuned_description_text(
            ORIGINAL,
            "arm.toml",
            &[elbow(None, Some(45.0))],
            &["run: idim identify d.csv --robot arm.tuned.toml".into()],
        )
        .unwrap();
        assert!(text.starts_with(TUNED_MARK), "{text}");
        assert!(
            text.contains("# my arm") && text.contains("kp = 40.0 # shared"),
            "{text}"
        );
        let parsed: toml::Table = toml::from_str(&text).unwrap();
        let joint = &parsed["joints"]["elbow"];
        assert_eq!(joint["kp"].as_float(), Some(44.000000000000014));
        assert_eq!(joint["kv"].as_float(), Some(4.4));
        assert_eq!(joint["fp"].as_float(), Some(45.0));
        assert!(joint.get("fq").is_none(), "{text}");
    }

    /// A joint without a table gets one; a tuned file tuned again keeps one mark.
    #[test]
    fn a_new_joint_table_and_a_retuned_file() {
        let shoulder = JointTuning {
            joint: "shoulder".into(),
            kp: 50.0,
            kv: 8.0,
            fq: Some(65.0),
            fp: None,
        };
        let notes = ["a note".to_string()];
        let once = tuned_description_text(
            ORIGINAL,
            "arm.toml",
            std::slice::from_ref(&shoulder),
            &notes,
        )
        .unwrap();
        let twice = tuned_description_text(&once, "arm.tuned.toml", &[shoulder], &notes).unwrap();
        assert_eq!(twice.matches("a note").count(), 1, "{twice}");
        assert_eq!(twice.matches(TUNED_MARK).count(), 1, "{twice}");
        assert!(twice.contains("# my arm"), "{twice}");
        let parsed: toml::Table = toml::from_str(&twice).unwrap();
        assert_eq!(parsed["joints"]["shoulder"]["fq"].as_float(), Some(65.0));
        assert_eq!(parsed["joints"]["elbow"]["fq"].as_float(), Some(30.0));
    }

    #[test]
    fn the_tuned_path_is_beside_the_original() {
        assert_eq!(
            tuned_path(Path::new("/a/b/arm.toml")),
            Path::new("/a/b/arm.tuned.toml")
        );
        assert_eq!(
            tuned_path(Path::new("arm.tuned.toml")),
            Path::new("arm.tuned.toml")
        );
    }

    #[test]
    fn a_description_that_does_not_parse_is_named() {
        let error = tuned_description_text("urdf = ", "arm.toml", &[], &[]).unwrap_err();
        assert!(error.starts_with("arm.toml: "), "{error}");
    }

    /// A newline in the source's name or a note stays inside its comment: the file reads
    /// back to the same keys (it injected `urdf = …` before).
    #[test]
    fn names_and_notes_cannot_inject_toml() {
        let text = tuned_description_text(
            ORIGINAL,
            "arm\nurdf = \"evil.urdf\"\n.toml",
            &[elbow(None, None)],
            &["idim tui 'd\r\n[defaults]\nkp = 1.csv'".into()],
        )
        .unwrap();
        let parsed: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(parsed["urdf"].as_str(), Some("arm.urdf"), "{text}");
        assert_eq!(parsed["defaults"]["kp"].as_float(), Some(40.0), "{text}");
        assert!(
            text.starts_with(&format!("{TUNED_MARK} from arm\\nurdf")),
            "{text}"
        );
    }

    /// Joints given as inline tables are tuned as well (`w` refused them before).
    #[test]
    fn inline_joint_tables_are_tuned() {
        for original in [
            "urdf = \"arm.urdf\"\njoints = { elbow = { kv = 4.0, fq = 30.0 } }\n",
            "urdf = \"arm.urdf\"\n[joints]\nelbow = { kv = 4.0, fq = 30.0 }\n",
        ] {
            let text =
                tuned_description_text(original, "arm.toml", &[elbow(None, Some(45.0))], &[])
                    .unwrap();
            let parsed: toml::Table = toml::from_str(&text).unwrap();
            let joint = &parsed["joints"]["elbow"];
            assert_eq!(joint["kv"].as_float(), Some(4.4), "{text}");
            assert_eq!(joint["fp"].as_float(), Some(45.0), "{text}");
            assert!(joint.get("fq").is_none(), "{text}");
            assert_eq!(parsed["urdf"].as_str(), Some("arm.urdf"), "{text}");
        }
    }
}
