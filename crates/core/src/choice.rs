//! [`Choice`]: a setting with a fixed set of values, defined once beside its type for every
//! front end. The command line parses it by [`Choice::name`] (with this crate's `clap`
//! feature, through [`impl_value_enum!`]), the inspector's combo boxes list [`Choice::ALL`]
//! with [`Choice::label`] and [`Choice::help`], and the reports print [`Choice::name`].

/// A setting whose values are the variants of a fieldless enum.
pub trait Choice: Copy + PartialEq + std::fmt::Debug + Send + Sync + 'static {
    /// Every value, in the order menus and reports list them.
    const ALL: &'static [Self];

    /// The name in reports, scene files and on the command line (where `-` may replace `_`).
    fn name(self) -> &'static str;

    /// The inspector's short label, citing the paper where the value comes from it.
    fn label(self) -> &'static str;

    /// One sentence on what the value does: the inspector's tooltip and `--help`'s text.
    fn help(self) -> &'static str;
}

/// Implements [`Choice`] (and `Display`: the name as typed, `-` for `_`) from one table of
/// `Variant => (name, label, help)`.
#[macro_export]
macro_rules! impl_choice {
    ($ty:ty { $($variant:ident => ($name:literal, $label:literal, $help:literal)),+ $(,)? }) => {
        impl $crate::choice::Choice for $ty {
            const ALL: &'static [Self] = &[$(Self::$variant),+];

            fn name(self) -> &'static str {
                match self { $(Self::$variant => $name),+ }
            }

            fn label(self) -> &'static str {
                match self { $(Self::$variant => $label),+ }
            }

            fn help(self) -> &'static str {
                match self { $(Self::$variant => $help),+ }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(&$crate::choice::Choice::name(*self).replace('_', "-"))
            }
        }
    };
}

/// Implements `clap::ValueEnum` for a [`Choice`]: each value is typed as its name with `-`
/// for `_` (the name itself is accepted too), and `--help` lists it with [`Choice::help`].
/// The crate that invokes it depends on clap with its `string` feature.
#[macro_export]
macro_rules! impl_value_enum {
    ($ty:ty) => {
        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                <Self as $crate::choice::Choice>::ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                use $crate::choice::Choice as _;
                let name = self.name();
                let typed = name.replace('_', "-");
                let value = clap::builder::PossibleValue::new(typed.clone()).help(self.help());
                Some(if typed == name { value } else { value.alias(name) })
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Choice;
    use crate::bounce::Bounce;
    use crate::indirect::Normalization;
    use crate::lit_cosine::TransferModel;
    use crate::sun::SunModel;
    use crate::{IndirectOperator, RuleSet};

    /// Every value is listed once, and its name is serde's (scene files and the inspector's
    /// saved settings read what reports print).
    fn check<T: Choice + serde::Serialize>() {
        for (i, value) in T::ALL.iter().enumerate() {
            assert!(!T::ALL[..i].contains(value), "{value:?} listed twice");
            assert_eq!(serde_json::to_string(value).unwrap(), format!("\"{}\"", value.name()));
            assert!(!value.label().is_empty() && value.help().ends_with('.'), "{value:?}");
        }
    }

    #[test]
    fn every_setting_lists_each_value_once_under_serdes_name() {
        check::<RuleSet>();
        check::<IndirectOperator>();
        check::<Normalization>();
        check::<Bounce>();
        check::<SunModel>();
        check::<TransferModel>();
    }

    #[cfg(feature = "clap")]
    #[test]
    fn the_command_line_accepts_both_spellings() {
        use clap::ValueEnum;
        assert_eq!(RuleSet::from_str("receiver-aware", false), Ok(RuleSet::ReceiverAware));
        assert_eq!(RuleSet::from_str("receiver_aware", false), Ok(RuleSet::ReceiverAware));
        assert_eq!(Normalization::from_str("solid-angle", false), Ok(Normalization::SolidAngle));
        assert!(IndirectOperator::from_str("bogus", false).is_err());
    }
}
