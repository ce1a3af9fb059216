//! Values with units (contract: `"2000rpm"`, `"5deg"`, `"0.5m/s"`; a bare number is SI).
//!
//! A [`Quantity`] keeps the dimension its unit implied, so that a drive speed written in rpm can be
//! refused for a prismatic joint when the scene is built.

/// The dimension a unit suffix implies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// rad, deg, rev.
    Angle,
    /// m, cm, mm.
    Length,
    /// rad/s, rpm, deg/s, rev/s.
    AngularSpeed,
    /// m/s, mm/s, cm/s.
    LinearSpeed,
    /// s, ms.
    Time,
}

/// A number in SI units, with the dimension its unit named (None for a bare number).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    /// The value in SI units (rad, m, rad/s, m/s, s).
    pub value: f64,
    /// The dimension its unit implied; `None` for a bare number, which fits any dimension.
    pub dim: Option<Dim>,
}

impl Quantity {
    /// A bare number, already in SI units, without a dimension.
    pub fn si(value: f64) -> Self {
        Self { value, dim: None }
    }
}

/// Parse `"2000rpm"`, `"5 deg"`, `"-0.5m/s"`, `"3"`: the value in SI and the unit's dimension.
/// Errors name what was wrong and list the accepted units.
pub fn parse_quantity(text: &str) -> Result<Quantity, String> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E') && is_exponent(t, i)))
        })
        .map_or(t.len(), |(i, _)| i);
    let (num, unit) = t.split_at(split);
    let value: f64 = num.trim().parse().map_err(|_| {
        format!("`{text}` is not a number with a unit (e.g. \"2000rpm\", \"5deg\", \"0.5m/s\")")
    })?;
    if !value.is_finite() {
        return Err(format!("`{text}` is not finite"));
    }
    let (factor, dim) = match unit.trim() {
        "" => return Ok(Quantity::si(value)),
        "rad" => (1.0, Dim::Angle),
        "deg" | "°" => (std::f64::consts::PI / 180.0, Dim::Angle),
        "rev" => (2.0 * std::f64::consts::PI, Dim::Angle),
        "m" => (1.0, Dim::Length),
        "cm" => (1e-2, Dim::Length),
        "mm" => (1e-3, Dim::Length),
        "rad/s" => (1.0, Dim::AngularSpeed),
        "deg/s" => (std::f64::consts::PI / 180.0, Dim::AngularSpeed),
        "rpm" | "rev/min" => (2.0 * std::f64::consts::PI / 60.0, Dim::AngularSpeed),
        "rev/s" | "Hz" => (2.0 * std::f64::consts::PI, Dim::AngularSpeed),
        "m/s" => (1.0, Dim::LinearSpeed),
        "cm/s" => (1e-2, Dim::LinearSpeed),
        "mm/s" => (1e-3, Dim::LinearSpeed),
        "s" => (1.0, Dim::Time),
        "ms" => (1e-3, Dim::Time),
        other => {
            return Err(format!(
                "unknown unit `{other}` in `{text}`; use one of rad, deg, rev, m, cm, mm, rad/s, deg/s, rpm, rev/s, m/s, cm/s, mm/s, s, ms"
            ))
        }
    };
    Ok(Quantity {
        value: value * factor,
        dim: Some(dim),
    })
}

fn is_exponent(t: &str, i: usize) -> bool {
    // `e` is an exponent only between a digit and a digit or sign: "1e3", "2.5E-4".
    let before = t[..i]
        .chars()
        .last()
        .is_some_and(|c| c.is_ascii_digit() || c == '.');
    let after = t[i + 1..]
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_digit() || c == '+' || c == '-');
    before && after
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpm_and_degrees_convert_to_si() {
        let q = parse_quantity("2000rpm").unwrap();
        assert!((q.value - 2000.0 * 2.0 * std::f64::consts::PI / 60.0).abs() < 1e-12);
        assert_eq!(q.dim, Some(Dim::AngularSpeed));
        let q = parse_quantity("2.5deg").unwrap();
        assert!((q.value - 2.5f64.to_radians()).abs() < 1e-15);
        assert_eq!(parse_quantity("1e-3").unwrap(), Quantity::si(1e-3));
        assert_eq!(parse_quantity("-0.5m/s").unwrap().value, -0.5);
    }

    #[test]
    fn unknown_unit_is_named() {
        let e = parse_quantity("3furlong").unwrap_err();
        assert!(e.contains("`furlong`"), "{e}");
        assert!(parse_quantity("abc").is_err());
    }
}
