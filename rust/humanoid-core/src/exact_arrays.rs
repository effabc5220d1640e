//! Fixed-length arrays in input files. toml's deserializer fills a
//! `[f64; N]` from the first N elements of a longer array and drops the
//! rest without a word, so `pose = [x, y, yaw, 5]` read as a pose and
//! `waypoints = [[x, y, yaw], ...]` as points whose yaw is ignored. Every
//! fixed-length field of a file takes its values through these, which
//! refuse any other length with serde's "invalid length" error (the same
//! as for a short array, with the file's line).

use serde::de::{Deserialize, Deserializer, Error};

fn exact<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let n = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(n, &format!("an array of length {N}").as_str()))
}

/// `#[serde(deserialize_with = "exact_arrays::array")]` on a `[f64; N]`.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    exact(Vec::<f64>::deserialize(d)?)
}

/// The same on an `Option<[f64; N]>` (with `#[serde(default)]`).
pub fn optional_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    exact(Vec::<f64>::deserialize(d)?).map(Some)
}

/// The same on a `Vec<[f64; N]>`.
pub fn arrays<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
    Vec::<Vec<f64>>::deserialize(d)?.into_iter().map(exact).collect()
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    struct File {
        #[serde(deserialize_with = "super::array")]
        pose: [f64; 3],
        #[serde(default, deserialize_with = "super::arrays")]
        points: Vec<[f64; 2]>,
    }

    #[test]
    fn only_the_stated_length_is_read() {
        let ok: File = toml::from_str("pose = [1, 2.5, 3]\npoints = [[0, 0], [1.0, 2.0]]\n").unwrap();
        assert_eq!(ok.pose, [1.0, 2.5, 3.0]);
        assert_eq!(ok.points, vec![[0.0, 0.0], [1.0, 2.0]]);
        for (text, length) in [
            (
                "pose = [1.0, 2.0, 3.0, 4.0]",
                "invalid length 4, expected an array of length 3",
            ),
            ("pose = [1.0, 2.0]", "invalid length 2, expected an array of length 3"),
            (
                "pose = [1.0, 2.0, 3.0]\npoints = [[0.0, 0.0, 0.7]]",
                "invalid length 3, expected an array of length 2",
            ),
            (
                "pose = [1.0, 2.0, 3.0]\npoints = [[0.0]]",
                "invalid length 1, expected an array of length 2",
            ),
        ] {
            let e = toml::from_str::<File>(text).unwrap_err().to_string();
            assert!(e.contains(length), "{text}: {e}");
        }
        // What the plain derive does, and why these exist: the fourth value is dropped.
        #[derive(Deserialize)]
        struct Plain {
            pose: [f64; 3],
        }
        assert_eq!(
            toml::from_str::<Plain>("pose = [1.0, 2.0, 3.0, 4.0]").unwrap().pose,
            [1.0, 2.0, 3.0]
        );
    }
}
