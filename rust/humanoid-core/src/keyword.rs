//! One-word settings (`validator = "full"`). serde's derived enums answer a
//! number or a table with "wanted string or table", which does not say what
//! the key takes; these name the words allowed, whatever was written.

use serde::de::{self, Deserializer, Unexpected, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// A unit enum written as one of its words.
pub trait Keyword: Copy + 'static {
    const ALL: &'static [Self];
    fn word(self) -> &'static str;
}

/// "`a` or `b`", "`a`, `b` or `c`".
pub fn allowed<T: Keyword>() -> String {
    let words: Vec<String> = T::ALL.iter().map(|k| format!("`{}`", k.word())).collect();
    match words.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => words.concat(),
    }
}

struct Words<T>(PhantomData<T>);

impl<T: Keyword> Visitor<'_> for Words<T> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "one of {}", allowed::<T>())
    }
    fn visit_str<E: de::Error>(self, s: &str) -> Result<T, E> {
        T::ALL
            .iter()
            .copied()
            .find(|k| k.word() == s)
            .ok_or_else(|| E::invalid_value(Unexpected::Str(s), &self))
    }
}

pub fn deserialize<'de, D: Deserializer<'de>, T: Keyword>(d: D) -> Result<T, D::Error> {
    d.deserialize_str(Words(PhantomData))
}

/// `keyword!(Validator { Paper => "paper", Full => "full" })`: the words,
/// `name()` and `Deserialize`.
macro_rules! keyword {
    ($t:ident { $($v:ident => $w:literal),+ $(,)? }) => {
        impl $t {
            pub fn name(self) -> &'static str {
                match self { $($t::$v => $w),+ }
            }
        }
        impl $crate::keyword::Keyword for $t {
            const ALL: &'static [Self] = &[$($t::$v),+];
            fn word(self) -> &'static str {
                self.name()
            }
        }
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $crate::keyword::deserialize(d)
            }
        }
    };
}
pub(crate) use keyword;

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Fruit {
        Apple,
        Pear,
        Plum,
    }
    keyword!(Fruit { Apple => "apple", Pear => "pear", Plum => "plum" });

    #[derive(serde::Deserialize, Debug)]
    struct Basket {
        #[allow(dead_code)]
        fruit: Fruit,
    }

    fn read(v: &str) -> Result<Fruit, String> {
        toml::from_str::<Basket>(&format!("fruit = {v}"))
            .map(|b| b.fruit)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn a_word_reads_and_anything_else_names_the_words() {
        assert_eq!(read("\"pear\""), Ok(Fruit::Pear));
        assert_eq!(allowed::<Fruit>(), "`apple`, `pear` or `plum`");
        for (v, got) in [
            ("\"fig\"", "invalid value: string \"fig\""),
            ("1", "invalid type: integer `1`"),
            ("true", "invalid type: boolean `true`"),
            ("{}", "invalid type: map"),
            ("[]", "invalid type: sequence"),
        ] {
            let e = read(v).unwrap_err();
            assert_eq!(e, format!("{got}, expected one of `apple`, `pear` or `plum`"), "{v}");
        }
    }
}
