//! The PneuNet's dimensions and its chamber cross-section.
//!
//! The same fields and defaults as `softskin.spa.PneuNetGeometry` (Python):
//! seed 001 Table 1 gives the length (120 mm) and the height (19 mm); the
//! width and the chamber layout are assumptions (`docs/spa.md`):
//! `n_chambers` rectangular boxes of wall thickness `wall` on a solid `base`
//! (the strain-limiting layer), separated by open `gap` slots down to the
//! base, with solid end blocks of length `end`.
//!
//! Coordinates: `z` is the height above the bottom face (the strain-limiting
//! plane of the moment balance).

use crate::{positive, SpaError};

/// A PneuNet with rectangular chambers (all lengths m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PneuNet {
    /// Total length `L` (m), seed 001 Table 1.
    pub length: f64,
    /// Total height `H` (m), seed 001 Table 1.
    pub height: f64,
    /// Total width `W` (m); assumption (seed 001's cell is illegible).
    pub width: f64,
    /// Number of chambers; assumption.
    pub n_chambers: u32,
    /// Thickness of every chamber wall (end walls, sides, roof) (m).
    pub wall: f64,
    /// Thickness of the solid base under the chambers (m).
    pub base: f64,
    /// Length of the open slot between neighbouring chambers (m).
    pub gap: f64,
    /// Length of the solid block at each end (m).
    pub end: f64,
}

impl Default for PneuNet {
    /// Seed 001 Table 1 (length, height) and the assumptions of
    /// `docs/spa.md`: width 20 mm, 8 chambers, 3 mm walls, 5 mm base, 2 mm
    /// gaps, 5 mm end blocks.
    fn default() -> Self {
        PneuNet {
            length: 0.120,
            height: 0.019,
            width: 0.020,
            n_chambers: 8,
            wall: 0.003,
            base: 0.005,
            gap: 0.002,
            end: 0.005,
        }
    }
}

impl PneuNet {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SpaError> {
        positive("geometry.length", self.length)?;
        positive("geometry.height", self.height)?;
        positive("geometry.width", self.width)?;
        positive("geometry.wall", self.wall)?;
        positive("geometry.base", self.base)?;
        positive("geometry.gap", self.gap)?;
        positive("geometry.end", self.end)?;
        if self.n_chambers == 0 {
            return Err(SpaError::Invalid {
                field: "geometry.n_chambers",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        let checks = [
            (
                "geometry.n_chambers",
                self.chamber_length(),
                "the chambers must fit in the length",
            ),
            (
                "geometry.height",
                self.chamber_height(),
                "must exceed base + wall",
            ),
            ("geometry.width", self.chamber_width(), "must exceed 2 wall"),
        ];
        for (field, inner, reason) in checks {
            if !(inner.is_finite() && inner > 0.0) {
                return Err(SpaError::Invalid {
                    field,
                    value: inner,
                    reason,
                });
            }
        }
        Ok(())
    }

    /// Inner length of one chamber along the actuator (m):
    /// `(L - 2 end - (n - 1) gap) / n - 2 wall`.
    pub fn chamber_length(&self) -> f64 {
        let n = f64::from(self.n_chambers);
        (self.length - 2.0 * self.end - (n - 1.0) * self.gap) / n - 2.0 * self.wall
    }

    /// Inner height of a chamber (m): `H - base - wall`.
    pub fn chamber_height(&self) -> f64 {
        self.height - self.base - self.wall
    }

    /// Inner width of a chamber (m): `W - 2 wall`.
    pub fn chamber_width(&self) -> f64 {
        self.width - 2.0 * self.wall
    }

    /// The length over which the walls stretch (m): the chambers' inner
    /// lengths, `n * chamber_length` (the end walls, gaps and end blocks
    /// bend little).
    pub fn bending_length(&self) -> f64 {
        f64::from(self.n_chambers) * self.chamber_length()
    }

    /// Area of the chamber's cross-section (m^2), on which the pressure
    /// pushes the end walls apart: `chamber_width * chamber_height`.
    pub fn cavity_area(&self) -> f64 {
        self.chamber_width() * self.chamber_height()
    }

    /// Height (m) of the cavity section's centroid above the bottom face:
    /// `base + chamber_height / 2`.
    pub fn cavity_centroid(&self) -> f64 {
        self.base + 0.5 * self.chamber_height()
    }

    /// The walls of the section through a chamber as bands
    /// `(z0, z1, width)` (m): base, the two side walls together, the roof.
    pub fn wall_bands(&self) -> [(f64, f64, f64); 3] {
        let roof0 = self.height - self.wall;
        [
            (0.0, self.base, self.width),
            (self.base, roof0, 2.0 * self.wall),
            (roof0, self.height, self.width),
        ]
    }

    /// Second moment of the wall section about the bottom face (m^4):
    /// `sum b (z1^3 - z0^3) / 3` over [`PneuNet::wall_bands`].
    pub fn second_moment(&self) -> f64 {
        self.wall_bands()
            .iter()
            .map(|&(z0, z1, b)| b * (z1 * z1 * z1 - z0 * z0 * z0) / 3.0)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_fits_seed_table1() {
        let g = PneuNet::default();
        g.validate().unwrap();
        // the parts add up to the length (seed 001 Table 1: 120 mm)
        let n = f64::from(g.n_chambers);
        let total = 2.0 * g.end + n * (g.chamber_length() + 2.0 * g.wall) + (n - 1.0) * g.gap;
        assert!((total - 0.120).abs() < 1e-12);
        assert!((g.chamber_height() + g.base + g.wall - 0.019).abs() < 1e-12);
    }

    #[test]
    fn second_moment_is_solid_box_minus_cavity() {
        // an independent form: the solid W x H block about its bottom face
        // less the cavity (chamber_width x chamber_height from z = base)
        let g = PneuNet::default();
        let top = g.base + g.chamber_height();
        let i = g.width * g.height.powi(3) / 3.0
            - g.chamber_width() * (top.powi(3) - g.base.powi(3)) / 3.0;
        assert!((i / g.second_moment() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_fields_are_named() {
        let g = PneuNet {
            wall: -1.0,
            ..PneuNet::default()
        };
        assert!(matches!(
            g.validate(),
            Err(SpaError::Invalid {
                field: "geometry.wall",
                ..
            })
        ));
        let g = PneuNet {
            n_chambers: 40,
            ..PneuNet::default()
        };
        assert!(matches!(
            g.validate(),
            Err(SpaError::Invalid {
                field: "geometry.n_chambers",
                ..
            })
        ));
        let g = PneuNet {
            height: 0.007,
            ..PneuNet::default()
        };
        assert!(matches!(
            g.validate(),
            Err(SpaError::Invalid {
                field: "geometry.height",
                ..
            })
        ));
        let g = PneuNet {
            width: f64::NAN,
            ..PneuNet::default()
        };
        assert!(matches!(
            g.validate(),
            Err(SpaError::Invalid {
                field: "geometry.width",
                ..
            })
        ));
    }
}
