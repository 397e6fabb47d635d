//! The numbers published in the paper (Oliveira et al., IFAC 2020), for side-by-side tables.

/// One row of the paper's Table 3 (U-turn of curvature 0.065, scania-24m, ds = 0.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// Objective alias `j1` .. `j5`.
    pub alias: &'static str,
    /// `max left`, m.
    pub max_left: f64,
    /// `max right` as printed, m. The paper prints -4.82 for j3 and j4 although the metric
    /// is a distance to the right (its own text reads "4.82 m" elsewhere); the sign is kept
    /// here and flagged where it is shown.
    pub max_right_printed: f64,
    /// `a_L - a_R`, m^2.
    pub area_left_minus_right: f64,
    /// CPU time of the MATLAB/CVX implementation, s.
    pub cpu_time_s: f64,
}

/// The paper's Table 3.
pub const TABLE3: [PaperRow; 5] = [
    PaperRow {
        alias: "j1",
        max_left: 8.34,
        max_right_printed: 2.06,
        area_left_minus_right: 312.0,
        cpu_time_s: 7.92,
    },
    PaperRow {
        alias: "j2",
        max_left: 1.79,
        max_right_printed: 7.83,
        area_left_minus_right: -302.0,
        cpu_time_s: 17.93,
    },
    PaperRow {
        alias: "j3",
        max_left: 4.79,
        max_right_printed: -4.82,
        area_left_minus_right: -5.0,
        cpu_time_s: 22.03,
    },
    PaperRow {
        alias: "j4",
        max_left: 4.25,
        max_right_printed: -4.82,
        area_left_minus_right: -406.0,
        cpu_time_s: 13.53,
    },
    PaperRow {
        alias: "j5",
        max_left: 4.70,
        max_right_printed: 4.78,
        area_left_minus_right: 4.0,
        cpu_time_s: 770.71,
    },
];

/// The paper's row for an objective alias.
pub fn table3(alias: &str) -> Option<&'static PaperRow> {
    TABLE3.iter().find(|r| r.alias == alias)
}

/// K the paper selects for the 24 m vehicle (scania-24m) from its U-turn search.
pub const K_SCANIA_24M: f64 = 0.45;
/// K the paper selects for the 17 m vehicle (cebon-17m) from its U-turn search.
pub const K_CEBON_17M: f64 = 0.40;

/// The paper's K for a vehicle preset, if it gives one.
pub fn paper_k(preset: &str) -> Option<f64> {
    match preset {
        "scania-24m" => Some(K_SCANIA_24M),
        "cebon-17m" => Some(K_CEBON_17M),
        _ => None,
    }
}
