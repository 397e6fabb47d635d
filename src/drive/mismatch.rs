//! Parameter mismatch of the truth vehicle (`--mismatch trailer_length=+0.3,...`): signed
//! changes of named vehicle parameters, applied to the nominal vehicle the planner knows.

use crate::error::{Error, Result};
use crate::vehicle::Vehicle;
use std::fmt;

/// A vehicle parameter the truth may differ in: the names of the scenario's `[vehicle]`
/// table, meaning unit 1 and the first towed unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Unit 1's wheelbase (its body's front end moves with it).
    Wheelbase,
    /// Unit 1's front overhang.
    FrontOverhang,
    /// Unit 1's rear overhang.
    RearOverhang,
    /// Unit 1's width, and that of every towed unit sharing it.
    Width,
    /// The hitch offset on unit 1 (the first towed unit's hitch).
    HitchOffset,
    /// The first towed unit's hitch-to-axle length (its body's front follows when it ends
    /// at the hitch).
    TrailerLength,
    /// The first towed unit's rear overhang.
    TrailerRearOverhang,
}

impl Parameter {
    /// Every parameter, in the order of the scenario schema.
    pub const ALL: [Parameter; 7] = [
        Parameter::Wheelbase,
        Parameter::FrontOverhang,
        Parameter::RearOverhang,
        Parameter::Width,
        Parameter::HitchOffset,
        Parameter::TrailerLength,
        Parameter::TrailerRearOverhang,
    ];

    /// The scenario schema's name.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Wheelbase => "wheelbase",
            Parameter::FrontOverhang => "front_overhang",
            Parameter::RearOverhang => "rear_overhang",
            Parameter::Width => "width",
            Parameter::HitchOffset => "hitch_offset",
            Parameter::TrailerLength => "trailer_length",
            Parameter::TrailerRearOverhang => "trailer_rear_overhang",
        }
    }

    /// Parses a name.
    pub fn parse(name: &str) -> Option<Parameter> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    fn needs_trailer(self) -> bool {
        matches!(
            self,
            Parameter::HitchOffset | Parameter::TrailerLength | Parameter::TrailerRearOverhang
        )
    }
}

/// Signed changes of vehicle parameters, each parameter at most once.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mismatch {
    /// `(parameter, change in metres)`, in the order given.
    pub changes: Vec<(Parameter, f64)>,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, (p, d)) in self.changes.iter().enumerate() {
            if k > 0 {
                f.write_str(",")?;
            }
            write!(f, "{}={d:+}", p.name())?;
        }
        Ok(())
    }
}

impl Mismatch {
    /// Parses `name=+delta,name=-delta,...` (metres; the sign is required, so that a change
    /// is not mistaken for a value). Errors name `field` (the flag) and the item.
    pub fn parse(text: &str, field: &str) -> Result<Mismatch> {
        let mut changes: Vec<(Parameter, f64)> = Vec::new();
        for item in text.split(',').map(str::trim) {
            if item.is_empty() {
                return Err(Error::invalid(
                    field,
                    format!("empty item in \"{text}\" (expected name=+delta,name=-delta,...)"),
                ));
            }
            let Some((name, value)) = item.split_once('=') else {
                return Err(Error::invalid(
                    field,
                    format!("\"{item}\" is not name=+delta or name=-delta"),
                ));
            };
            let (name, value) = (name.trim(), value.trim());
            let p = Parameter::parse(name).ok_or_else(|| {
                Error::invalid(
                    format!("{field} {name}"),
                    format!(
                        "unknown vehicle parameter (known: {})",
                        Parameter::ALL.map(Parameter::name).join(", ")
                    ),
                )
            })?;
            let named = format!("{field} {name}");
            if !(value.starts_with('+') || value.starts_with('-')) {
                return Err(Error::invalid(
                    named,
                    format!("\"{value}\" must be a signed change in metres, such as +0.3 or -0.1"),
                ));
            }
            let delta: f64 = value.parse().map_err(|_| {
                Error::invalid(&named, format!("\"{value}\" is not a number of metres"))
            })?;
            if !delta.is_finite() {
                return Err(Error::invalid(named, format!("{value} is not finite")));
            }
            if changes.iter().any(|(q, _)| *q == p) {
                return Err(Error::invalid(named, "is given twice"));
            }
            changes.push((p, delta));
        }
        Ok(Mismatch { changes })
    }

    /// True when nothing changes.
    pub fn is_empty(&self) -> bool {
        self.changes.iter().all(|(_, d)| *d == 0.0)
    }

    /// The nominal vehicle with the changes, validated; errors name `field` and the
    /// parameter.
    pub fn apply(&self, nominal: &Vehicle, field: &str) -> Result<Vehicle> {
        let mut v = nominal.clone();
        for &(p, d) in &self.changes {
            let named = format!("{field} {}", p.name());
            if p.needs_trailer() && v.trailers.is_empty() {
                return Err(Error::invalid(
                    named,
                    "the vehicle has no towed unit (a rigid vehicle)",
                ));
            }
            match p {
                Parameter::Wheelbase => v.wheelbase += d,
                Parameter::FrontOverhang => v.front_overhang += d,
                Parameter::RearOverhang => v.rear_overhang += d,
                Parameter::Width => {
                    for t in v.trailers.iter_mut().filter(|t| t.width == nominal.width) {
                        t.width += d;
                    }
                    v.width += d;
                }
                Parameter::HitchOffset => v.trailers[0].hitch_offset += d,
                Parameter::TrailerLength => {
                    let t = &mut v.trailers[0];
                    if t.front == t.length {
                        t.front += d;
                    }
                    t.length += d;
                }
                Parameter::TrailerRearOverhang => v.trailers[0].rear_overhang += d,
            }
        }
        v.validate().map_err(|e| {
            Error::invalid(
                field,
                format!("{self} makes the truth vehicle invalid: {e}"),
            )
        })?;
        Ok(v)
    }
}
