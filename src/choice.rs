//! Enumerated values with one list of names: the same names are read and written by the
//! command line, the settings file, the interface, scripts and the JSON reports.
//!
//! An enum declared with [`choice_enum!`](crate::choice_enum) gets its serde names, its
//! accepted aliases and a one-line help per variant from that single declaration.

/// The name, aliases and help line of one variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChoiceInfo {
    /// The canonical name (written, and shown).
    pub name: &'static str,
    /// Other spellings that are read as this variant.
    pub aliases: &'static [&'static str],
    /// One line of help.
    pub help: &'static str,
}

/// An enum whose variants have names.
pub trait Choice: Copy + PartialEq + 'static {
    /// The variants, in declaration order.
    const VARIANTS: &'static [Self];
    /// Their names, aliases and help, in the same order.
    const INFO: &'static [ChoiceInfo];

    /// The canonical name of this variant.
    fn name(self) -> &'static str {
        let i = Self::VARIANTS
            .iter()
            .position(|v| *v == self)
            .expect("every variant is listed");
        Self::INFO[i].name
    }

    /// The variant a name or alias stands for.
    fn from_name(text: &str) -> Option<Self> {
        Self::INFO
            .iter()
            .position(|c| c.name == text || c.aliases.contains(&text))
            .map(|i| Self::VARIANTS[i])
    }
}

/// Whether `value` is its type's default: settings whose default leaves them out of the
/// JSON (`skip_serializing_if = "crate::choice::is_default"`), so that reports made
/// before they existed read the same.
pub fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

/// "a, b or c": the names of `info`, for messages.
pub fn expected(info: &[ChoiceInfo]) -> String {
    let names: Vec<&str> = info.iter().map(|c| c.name).collect();
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// Declares an enum of named variants: `Variant = "name" | "alias"`, each with a doc line;
/// `enum Name default Variant { … }` also gives it a default.
#[macro_export]
macro_rules! choice_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident default $default:ident { $($body:tt)* }
    ) => {
        $crate::choice_enum! { $(#[$meta])* $vis enum $name { $($body)* } }

        #[allow(clippy::derivable_impls)]
        impl Default for $name {
            fn default() -> Self {
                $name::$default
            }
        }
    };
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[doc = $doc:literal])* $variant:ident = $text:literal $(| $alias:literal)* ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        $vis enum $name {
            $( $(#[doc = $doc])* #[serde(rename = $text $(, alias = $alias)*)] $variant, )+
        }

        impl $crate::choice::Choice for $name {
            const VARIANTS: &'static [Self] = &[$($name::$variant),+];
            const INFO: &'static [$crate::choice::ChoiceInfo] = &[$(
                $crate::choice::ChoiceInfo {
                    name: $text,
                    aliases: &[$($alias),*],
                    help: concat!($($doc),*),
                }
            ),+];
        }
    };
}
