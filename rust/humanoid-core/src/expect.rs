//! `[expect]` of a scenario: the bounds a walk must keep, on what
//! `metrics.json` measures, for `harness check`. Keys carry their units; a
//! margin is a floor, an error or a count a ceiling. `[expect]` applies to
//! every mode, `[expect.open-loop]`, `[expect.naive]` and
//! `[expect.corrected]` to one, over the common keys.
//!
//! ```toml
//! [expect]
//! falls = 0
//! [expect.corrected]
//! final_error_m = 0.02
//! zmp_margin_p01_m = 0.005
//! ```

use crate::controller::Mode;

/// Whether a bound is a floor (the measured value must be at least it) or
/// a ceiling (at most).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    AtLeast,
    AtMost,
}

/// What a bound's value may be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A length that may be negative (a margin outside the polygon), m.
    Margin,
    /// A non-negative length, m.
    Length,
    /// A count of events.
    Count,
}

/// Every key `[expect]` takes: name, sense, kind.
const KEYS: [(&str, Sense, Kind); 9] = [
    ("zmp_margin_p01_m", Sense::AtLeast, Kind::Margin),
    ("zmp_margin_min_m", Sense::AtLeast, Kind::Margin),
    ("final_error_m", Sense::AtMost, Kind::Length),
    ("footstep_error_max_m", Sense::AtMost, Kind::Length),
    ("zmp_tracking_rms_m", Sense::AtMost, Kind::Length),
    ("falls", Sense::AtMost, Kind::Count),
    ("obstacle_contacts", Sense::AtMost, Kind::Count),
    ("corrections_rejected", Sense::AtMost, Kind::Count),
    ("ik_misses", Sense::AtMost, Kind::Count),
];

/// One bound: the key, whether it is a floor or a ceiling, its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    pub key: &'static str,
    pub sense: Sense,
    pub value: f64,
}

/// The bounds of `[expect]`: the common ones and each mode's, as written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expectations {
    pub common: Vec<Bound>,
    /// (mode name, its bounds), in `Mode::NAMES` order.
    pub modes: Vec<(&'static str, Vec<Bound>)>,
}

fn allowed() -> String {
    KEYS.iter().map(|(k, _, _)| *k).collect::<Vec<_>>().join(", ")
}

/// `key = value` at `where_` (`expect` or `expect.MODE`) as a bound.
pub fn bound(where_: &str, key: &str, value: &toml::Value) -> Result<Bound, String> {
    let Some(&(name, sense, kind)) = KEYS.iter().find(|(k, _, _)| *k == key) else {
        return Err(format!(
            "unknown key {where_}.{key} (allowed: {}; a mode's own table is [expect.MODE] with MODE one of {})",
            allowed(),
            Mode::NAMES.join(", ")
        ));
    };
    let v = match (kind, value) {
        (Kind::Count, toml::Value::Integer(i)) if *i >= 0 => *i as f64,
        (Kind::Count, other) => {
            return Err(format!(
                "{where_}.{key} = {other} must be a whole number of events, 0 or more"
            ))
        }
        (_, toml::Value::Float(f)) if f.is_finite() => *f,
        (_, toml::Value::Integer(i)) => *i as f64,
        (_, other) => return Err(format!("{where_}.{key} = {other} must be a finite number of metres")),
    };
    if kind == Kind::Length && v < 0.0 {
        return Err(format!(
            "{where_}.{key} = {v} must be 0 or more: it is a ceiling on a length that is never negative"
        ));
    }
    Ok(Bound {
        key: name,
        sense,
        value: v,
    })
}

fn bounds(where_: &str, t: &toml::Table) -> Result<Vec<Bound>, String> {
    t.iter().map(|(k, v)| bound(where_, k, v)).collect()
}

impl Expectations {
    /// `[expect]` as written, every key and value checked.
    pub fn from_table(t: &toml::Table) -> Result<Self, String> {
        let mut out = Expectations::default();
        let mut common = toml::Table::new();
        for (k, v) in t {
            match (Mode::NAMES.iter().find(|m| **m == k.as_str()), v) {
                (Some(mode), toml::Value::Table(sub)) => out.modes.push((mode, bounds(&format!("expect.{k}"), sub)?)),
                (Some(_), other) => return Err(format!("expect.{k} = {other} must be a table of bounds")),
                (None, _) => {
                    common.insert(k.clone(), v.clone());
                }
            }
        }
        out.common = bounds("expect", &common)?;
        out.modes.sort_by_key(|(m, _)| Mode::NAMES.iter().position(|n| n == m));
        Ok(out)
    }

    /// The bounds `mode` is held to: the common ones, each replaced by the
    /// mode's own where it has one.
    pub fn for_mode(&self, mode: &str) -> Vec<Bound> {
        let own = self
            .modes
            .iter()
            .find(|(m, _)| *m == mode)
            .map(|(_, b)| b.as_slice())
            .unwrap_or(&[]);
        let mut out: Vec<Bound> = self
            .common
            .iter()
            .filter(|b| !own.iter().any(|o| o.key == b.key))
            .cloned()
            .collect();
        out.extend(own.iter().cloned());
        out.sort_by_key(|b| KEYS.iter().position(|(k, _, _)| *k == b.key));
        out
    }

    /// The modes a table of their own names.
    pub fn named_modes(&self) -> Vec<&'static str> {
        self.modes.iter().map(|(m, _)| *m).collect()
    }
}

/// Every key `[expect]` takes, with its sense: for the harness's tables.
pub fn keys() -> Vec<(&'static str, Sense)> {
    KEYS.iter().map(|(k, s, _)| (*k, *s)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Expectations, String> {
        Expectations::from_table(&toml::from_str(text).unwrap())
    }

    #[test]
    fn a_mode_table_overrides_the_common_bounds() {
        let e = parse("falls = 0\nfinal_error_m = 0.5\n[corrected]\nfinal_error_m = 0.02\nzmp_margin_p01_m = 0.005\n")
            .unwrap();
        assert_eq!(e.named_modes(), vec!["corrected"]);
        let c = e.for_mode("corrected");
        let pairs: Vec<_> = c.iter().map(|b| (b.key, b.value)).collect();
        assert_eq!(
            pairs,
            vec![("zmp_margin_p01_m", 0.005), ("final_error_m", 0.02), ("falls", 0.0)]
        );
        assert_eq!(c[0].sense, Sense::AtLeast);
        assert_eq!(c[1].sense, Sense::AtMost);
        let o: Vec<_> = e.for_mode("open-loop").iter().map(|b| (b.key, b.value)).collect();
        assert_eq!(o, vec![("final_error_m", 0.5), ("falls", 0.0)]);
    }

    #[test]
    fn bad_keys_and_bounds_name_what_is_allowed() {
        for (text, named) in [
            (
                "final_error = 0.02",
                "unknown key expect.final_error (allowed: zmp_margin_p01_m",
            ),
            (
                "[corrected]\nfalls = 0.5",
                "expect.corrected.falls = 0.5 must be a whole number",
            ),
            (
                "falls = -1",
                "expect.falls = -1 must be a whole number of events, 0 or more",
            ),
            (
                "final_error_m = -0.01",
                "expect.final_error_m = -0.01 must be 0 or more",
            ),
            (
                "final_error_m = 'small'",
                "expect.final_error_m = \"small\" must be a finite number",
            ),
            ("final_error_m = nan", "must be a finite number"),
            ("corrected = 1", "expect.corrected = 1 must be a table of bounds"),
            ("[walking]\nfalls = 0", "unknown key expect.walking"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(named), "{text}: {e}");
        }
        // A margin floor may be below zero: just outside the polygon.
        assert_eq!(parse("zmp_margin_min_m = -0.01").unwrap().common[0].value, -0.01);
    }
}
