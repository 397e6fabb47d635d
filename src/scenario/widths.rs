//! `road.left_width` / `road.right_width`: a number, or a table of `[s, width]` stations
//! (DESIGN "Scenario file"), and their one validation into [`Widths`].
//!
//! ```toml
//! left_width = 3.5                                   # the same everywhere
//! right_width = [[0.0, 3.5], [20.0, 6.0], [35.0, 3.5]] # linear between, constant beyond
//! ```
//!
//! Both forms become the library's [`Widths`]: two numbers stay `Widths::Constant`; anything
//! with a table becomes one `Widths::Table` over the union of both sides' stations, which
//! represents the two piecewise-linear functions exactly (each is linear between consecutive
//! union stations).

use crate::error::{short, Error, Result};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};
use std::fmt;

use crate::road::Widths;

/// One road width as written in a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum WidthSpec {
    /// The same width everywhere, m.
    Constant(f64),
    /// Stations as written, each `[s, width]` in metres. Kept as read (any number of values
    /// per station) so that [`road_widths`] can name a station of the wrong shape by its
    /// index; a bare number where a station belongs is kept as a one-value station.
    Stations(Vec<Vec<f64>>),
}

impl From<f64> for WidthSpec {
    fn from(w: f64) -> WidthSpec {
        WidthSpec::Constant(w)
    }
}

impl WidthSpec {
    /// Stations from `(s, width)` pairs.
    pub fn stations(points: impl IntoIterator<Item = (f64, f64)>) -> WidthSpec {
        WidthSpec::Stations(points.into_iter().map(|(s, w)| vec![s, w]).collect())
    }

    /// The width when it is the same everywhere.
    pub fn constant(&self) -> Option<f64> {
        match self {
            WidthSpec::Constant(w) => Some(*w),
            WidthSpec::Stations(_) => None,
        }
    }
}

/// The scenario's two widths, validated, as the road's [`Widths`]; errors name the field
/// (`road.left_width`), the station index and what is wrong.
pub fn road_widths(left: Option<&WidthSpec>, right: Option<&WidthSpec>) -> Result<Widths> {
    let left = Profile::validate("road.left_width", left)?;
    let right = Profile::validate("road.right_width", right)?;
    Ok(match (&left, &right) {
        (Profile::Constant(l), Profile::Constant(r)) => Widths::Constant {
            left: *l,
            right: *r,
        },
        _ => {
            let mut s: Vec<f64> = left.stations().chain(right.stations()).collect();
            s.sort_by(f64::total_cmp);
            s.dedup();
            // At least one side is a table of at least one station, so `s` is not empty.
            Widths::Table {
                left: s.iter().map(|&x| left.at(x)).collect(),
                right: s.iter().map(|&x| right.at(x)).collect(),
                s,
            }
        }
    })
}

/// One validated side.
enum Profile {
    Constant(f64),
    /// Strictly increasing `s`, positive finite widths.
    Table(Vec<(f64, f64)>),
}

impl Profile {
    fn validate(field: &str, spec: Option<&WidthSpec>) -> Result<Profile> {
        let Some(spec) = spec else {
            return Err(Error::invalid(
                field,
                "missing (a road needs left_width, right_width and segments, or xodr and route)",
            ));
        };
        match spec {
            WidthSpec::Constant(w) => {
                positive_width(field, *w)?;
                Ok(Profile::Constant(*w))
            }
            WidthSpec::Stations(rows) => {
                if rows.is_empty() {
                    return Err(Error::invalid(
                        field,
                        "the station table is empty: give a number, or stations [[s, width], ...]",
                    ));
                }
                let mut out: Vec<(f64, f64)> = Vec::with_capacity(rows.len());
                for (j, row) in rows.iter().enumerate() {
                    let at = format!("{field}[{j}]");
                    let [s, w] = row[..] else {
                        return Err(Error::invalid(
                            at,
                            format!(
                                "a station is [s, width] (two numbers), got {} number(s) {row:?}; write {} = [[s, width], ...]",
                                row.len(),
                                field.rsplit('.').next().unwrap_or(field)
                            ),
                        ));
                    };
                    if !s.is_finite() {
                        return Err(Error::invalid(
                            at,
                            format!("station s must be finite, got {s}"),
                        ));
                    }
                    positive_width(&at, w)?;
                    if let Some(&(prev, _)) = out.last() {
                        if s <= prev {
                            return Err(Error::invalid(
                                at,
                                format!(
                                    "station s = {} is not greater than the previous station's s = {} (stations must be in increasing s)",
                                    short(s),
                                    short(prev)
                                ),
                            ));
                        }
                    }
                    out.push((s, w));
                }
                Ok(Profile::Table(out))
            }
        }
    }

    fn stations(&self) -> impl Iterator<Item = f64> + '_ {
        let table: &[(f64, f64)] = match self {
            Profile::Constant(_) => &[],
            Profile::Table(t) => t,
        };
        table.iter().map(|p| p.0)
    }

    /// The width at `s`: linear between stations, constant beyond the ends.
    fn at(&self, s: f64) -> f64 {
        match self {
            Profile::Constant(w) => *w,
            Profile::Table(t) => {
                let j = t.partition_point(|p| p.0 <= s);
                if j == 0 {
                    return t[0].1;
                }
                if j == t.len() {
                    return t[j - 1].1;
                }
                let ((s0, w0), (s1, w1)) = (t[j - 1], t[j]);
                if s == s0 {
                    return w0;
                }
                w0 + (s - s0) / (s1 - s0) * (w1 - w0)
            }
        }
    }
}

fn positive_width(field: &str, w: f64) -> Result<()> {
    if w.is_finite() && w > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a positive finite width, got {}", short(w)),
        ))
    }
}

impl Serialize for WidthSpec {
    fn serialize<S: Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            WidthSpec::Constant(w) => ser.serialize_f64(*w),
            WidthSpec::Stations(rows) => {
                let mut seq = ser.serialize_seq(Some(rows.len()))?;
                for row in rows {
                    seq.serialize_element(row)?;
                }
                seq.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for WidthSpec {
    fn deserialize<D: Deserializer<'de>>(de: D) -> std::result::Result<WidthSpec, D::Error> {
        de.deserialize_any(WidthVisitor)
    }
}

struct WidthVisitor;

impl<'de> Visitor<'de> for WidthVisitor {
    type Value = WidthSpec;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a width in metres or a table of [s, width] stations")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<WidthSpec, E> {
        Ok(WidthSpec::Constant(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<WidthSpec, E> {
        Ok(WidthSpec::Constant(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<WidthSpec, E> {
        Ok(WidthSpec::Constant(v as f64))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<WidthSpec, A::Error> {
        let mut rows = Vec::new();
        while let Some(Station(row)) = seq.next_element()? {
            rows.push(row);
        }
        Ok(WidthSpec::Stations(rows))
    }
}

/// One station as read: a list of numbers, or a bare number (kept so that validation can say
/// which station is not a pair).
struct Station(Vec<f64>);

impl<'de> Deserialize<'de> for Station {
    fn deserialize<D: Deserializer<'de>>(de: D) -> std::result::Result<Station, D::Error> {
        de.deserialize_any(StationVisitor)
    }
}

struct StationVisitor;

impl<'de> Visitor<'de> for StationVisitor {
    type Value = Station;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a station [s, width] of two numbers")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Station, E> {
        Ok(Station(vec![v]))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Station, E> {
        Ok(Station(vec![v as f64]))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Station, E> {
        Ok(Station(vec![v as f64]))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Station, A::Error> {
        let mut row = Vec::new();
        while let Some(x) = seq.next_element::<Number>()? {
            row.push(x.0);
        }
        Ok(Station(row))
    }
}

/// A TOML number, integer or float.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(de: D) -> std::result::Result<Number, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        de.deserialize_any(V)
    }
}
