//! Loading a hand by name: the dispatch of [`Hand::load`] to the built-in hand, a hand file
//! ([`crate::file`], TOML) or a URDF ([`crate::urdf`]), chosen by the spec's extension.
//!
//! This module sits above the format modules: they know nothing of [`LoadOptions`] or of
//! each other.

use crate::error::{KinematicsErrorKind, Result};
use crate::hand::{Hand, LoadOptions};
use crate::urdf::UrdfOptions;

impl From<&LoadOptions> for UrdfOptions {
    fn from(o: &LoadOptions) -> Self {
        UrdfOptions {
            fingertips: o.fingertips.clone(),
            tip_offset: o.tip_offset,
            palm_link: o.palm_link.clone(),
            tip_radius: o.tip_radius,
        }
    }
}

impl Hand {
    /// Loads a hand from `spec`: `yaskawa` or `builtin:yaskawa` (the built-in
    /// [`Hand::yaskawa`]), a `.toml` hand file, or a `.urdf` file (with
    /// `options.fingertips`). Then converts to `options.units` and applies
    /// `options.palm_offset` (in the converted units).
    pub fn load(spec: &str, options: &LoadOptions) -> Result<Hand> {
        let lower = spec.to_ascii_lowercase();
        let mut hand = if spec == "yaskawa" || spec == "builtin:yaskawa" {
            Hand::yaskawa()
        } else if lower.ends_with(".toml") {
            Hand::from_toml_file(spec)?
        } else if lower.ends_with(".urdf") {
            Hand::from_urdf_file(spec, &UrdfOptions::from(options))?
        } else {
            return Err(KinematicsErrorKind::InvalidOption {
                name: "hand",
                message: format!("`{spec}` is neither `yaskawa` nor a .toml or .urdf file"),
            }
            .into());
        };
        if let Some(u) = options.units {
            hand = hand.in_units(u);
        }
        if let Some(z) = options.palm_offset {
            hand = hand.with_palm_offset(z)?;
        }
        Ok(hand)
    }
}
