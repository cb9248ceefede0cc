//! Options with a fixed set of named values, owned by the library that uses them.
//!
//! A library enum that a user picks by name (a command law, a cross-validation key, a road
//! class, an integrator) implements [`Choice`] once: its values, their names and the spellings
//! also accepted. The binary turns every such type into a command-line value parser that lists
//! the names in `--help` and in its error message, and model files, sidecars and reports use the
//! same names, so the valid names are written in one place.

/// A value picked by name from a fixed set.
pub trait Choice: Copy + PartialEq + Sized + Send + Sync + 'static {
    /// Every value, in the order a user is shown them.
    const ALL: &'static [Self];

    /// The name a user types and files hold.
    fn name(self) -> &'static str;

    /// Other spellings accepted on input (never written).
    fn aliases(self) -> &'static [&'static str] {
        &[]
    }

    /// One line of help for this value (empty: none).
    fn about(self) -> &'static str {
        ""
    }

    /// The value named `s`: case-insensitive, with `_` and spaces read as `-`, surrounding
    /// white space ignored; aliases accepted.
    fn from_name(s: &str) -> Option<Self> {
        let key = normalise(s);
        Self::ALL
            .iter()
            .copied()
            .find(|c| normalise(c.name()) == key || c.aliases().iter().any(|a| normalise(a) == key))
    }

    /// The names, as a message lists them: `a, b or c`.
    fn expected() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|c| c.name()).collect();
        match names.split_last() {
            None => String::new(),
            Some((last, [])) => (*last).to_owned(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        }
    }

    /// The value whose name is closest to a misspelt `s` (at most a third of its letters edited,
    /// and at least one), for a "did you mean" hint; `None` when no name is that close.
    fn suggest(s: &str) -> Option<Self> {
        let key = normalise(s);
        let limit = (key.chars().count() / 3).max(1);
        Self::ALL
            .iter()
            .copied()
            .map(|c| (edit_distance(&key, &normalise(c.name())), c))
            .filter(|(d, _)| *d <= limit)
            .min_by_key(|(d, _)| *d)
            .map(|(_, c)| c)
    }

    /// [`Self::from_name`], or a message that names what was found and what is expected (and the
    /// closest name, when one is close).
    ///
    /// # Errors
    /// A name that is not one of [`Self::ALL`]'s (or their aliases).
    fn parse_choice(s: &str) -> std::result::Result<Self, String> {
        Self::from_name(s).ok_or_else(|| {
            let hint = Self::suggest(s).map_or_else(String::new, |c| format!(" (did you mean '{}'?)", c.name()));
            format!("expected {}, found '{}'{hint}", Self::expected(), s.trim())
        })
    }
}

/// Levenshtein distance between two names (insertions, deletions and substitutions of
/// characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1).min(row[j] + 1).min(diag + usize::from(ca != *cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

fn normalise(s: &str) -> String {
    s.trim().to_ascii_lowercase().replace(['_', ' '], "-")
}

/// Implements [`std::fmt::Display`] (the [`Choice::name`]) and [`std::str::FromStr`]
/// ([`Choice::parse_choice`]) for [`Choice`] types, so that they print and parse by their names
/// everywhere.
#[macro_export]
macro_rules! choice_display_from_str {
    ($($t:ty),+ $(,)?) => {$(
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::Choice::name(*self))
            }
        }
        impl ::std::str::FromStr for $t {
            type Err = ::std::string::String;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                <$t as $crate::Choice>::parse_choice(s)
            }
        }
    )+};
}

#[cfg(test)]
mod tests {
    use super::Choice;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Law {
        Linear,
        HerschelBulkley,
        Exp,
    }

    impl Choice for Law {
        const ALL: &'static [Self] = &[Self::Linear, Self::HerschelBulkley, Self::Exp];
        fn name(self) -> &'static str {
            match self {
                Self::Linear => "linear",
                Self::HerschelBulkley => "herschel-bulkley",
                Self::Exp => "exponential",
            }
        }
        fn aliases(self) -> &'static [&'static str] {
            if self == Self::Exp { &["exp"] } else { &[] }
        }
    }

    crate::choice_display_from_str!(Law);

    #[test]
    fn every_name_and_alias_reads_back_as_its_value() {
        for &l in Law::ALL {
            assert_eq!(Law::from_name(l.name()), Some(l));
            assert_eq!(l.to_string().parse::<Law>(), Ok(l), "Display and FromStr are inverse");
            for a in l.aliases() {
                assert_eq!(Law::from_name(a), Some(l));
            }
        }
        // case, surrounding space, `_` and ` ` for `-`
        assert_eq!(Law::from_name("  Herschel_Bulkley "), Some(Law::HerschelBulkley));
        assert_eq!(Law::from_name("HERSCHEL BULKLEY"), Some(Law::HerschelBulkley));
        assert_eq!(Law::from_name("EXP"), Some(Law::Exp));
        assert_eq!(Law::from_name(""), None);
        assert_eq!(Law::from_name("linea"), None);
    }

    #[test]
    fn an_unknown_name_lists_every_name_once() {
        assert_eq!(Law::expected(), "linear, herschel-bulkley or exponential");
        assert_eq!(
            " cubic ".parse::<Law>(),
            Err("expected linear, herschel-bulkley or exponential, found 'cubic'".to_owned())
        );
    }

    #[test]
    fn a_misspelt_name_suggests_the_closest_one() {
        // edit distances by hand: "linaer" is two substitutions from "linear", "herschel-bulkly"
        // one deletion from "herschel-bulkley", "exponentail" two from "exponential"
        assert_eq!(super::edit_distance("linaer", "linear"), 2);
        assert_eq!(super::edit_distance("", "abc"), 3);
        assert_eq!(super::edit_distance("kitten", "sitting"), 3);
        assert_eq!(Law::suggest("linaer"), Some(Law::Linear));
        assert_eq!(Law::suggest("Herschel_Bulkly"), Some(Law::HerschelBulkley));
        assert_eq!(Law::suggest("exponentail"), Some(Law::Exp));
        // nothing close: no guess
        assert_eq!(Law::suggest("cubic"), None);
        assert_eq!(Law::suggest("x"), None);
        assert_eq!(
            "linaer".parse::<Law>(),
            Err("expected linear, herschel-bulkley or exponential, found 'linaer' (did you mean 'linear'?)".to_owned())
        );
    }
}
