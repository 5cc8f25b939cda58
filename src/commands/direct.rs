//! The options of `choreo dance` that direct the dance (issue 24): `--style`, `--force`,
//! `--energy`, turned into the generator's [`Direction`].

use choreo_model::Direction;
use clap::Args;

/// How the dance is directed.
#[derive(Args, Debug, Clone, Default)]
pub struct DirectionArgs {
    /// Dance this style: one of the model's (the built-in model's are cha-cha, rumba, tango
    /// and waltz), or `auto`, the style the song's metre and tempo choose (the default). A
    /// style whose metre does not fit the song's (a waltz on a song in four) is refused
    /// unless --force.
    #[arg(long, value_name = "STYLE")]
    style: Option<String>,
    /// With --style: dance it even where its metre does not fit the song's, on bars of the
    /// style's own metre counted from the song's first downbeat.
    #[arg(long, requires = "style")]
    force: bool,
    /// How lively: a number from 0 (calm) to 1 (lively), or `low`, `normal`, `high` (0.2,
    /// 0.5, 0.8). Absent: the default dance.
    #[arg(long, value_name = "0..1", value_parser = parse_energy, allow_negative_numbers = true)]
    energy: Option<f64>,
}

impl DirectionArgs {
    /// The direction the options ask for (`--style auto` asks none).
    pub fn direction(&self) -> Direction {
        Direction {
            style: self.style.clone().filter(|s| s != "auto"),
            force_style: self.force,
            energy: self.energy,
            ..Direction::default()
        }
    }
}

/// `--energy`: a number from 0 to 1, or one of the named levels.
pub fn parse_energy(text: &str) -> Result<f64, String> {
    let value = match text.trim() {
        "low" => 0.2,
        "normal" => 0.5,
        "high" => 0.8,
        other => other.parse::<f64>().map_err(|_| {
            format!("{other:?} is neither a number from 0 to 1 nor low, normal or high")
        })?,
    };
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(format!("{value} is outside 0 (calm) to 1 (lively)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_levels_and_numbers() {
        assert_eq!(parse_energy("low"), Ok(0.2));
        assert_eq!(parse_energy("normal"), Ok(0.5));
        assert_eq!(parse_energy("high"), Ok(0.8));
        assert_eq!(parse_energy("0.35"), Ok(0.35));
        assert!(parse_energy("1.5").is_err());
        assert!(parse_energy("NaN").is_err());
        assert!(parse_energy("-0.1").is_err());
        assert!(
            parse_energy("loud")
                .unwrap_err()
                .contains("low, normal or high")
        );
    }

    #[test]
    fn auto_is_no_style() {
        let args = DirectionArgs {
            style: Some("auto".into()),
            ..DirectionArgs::default()
        };
        assert!(args.direction().is_default());
        let args = DirectionArgs {
            style: Some("rumba".into()),
            force: true,
            energy: Some(0.8),
        };
        let d = args.direction();
        assert_eq!(d.style.as_deref(), Some("rumba"));
        assert!(d.force_style && d.energy == Some(0.8));
    }
}
