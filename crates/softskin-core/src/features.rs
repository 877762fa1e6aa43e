//! Model features: the paper's factorial switches C/G/F/I (seed 000
//! section 4.1.1; spec section 6) and the effects added since.

/// Which physical effects the model includes.
///
/// The paper's previous model (Case et al. 2019) is [`Features::PREVIOUS`]:
/// none of C/G/F/I and a state of `(kx, ky)` only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Features {
    /// C: the centerline stretch `lambda` is free (eq. 17c); off: `lambda = 1`.
    pub compressibility: bool,
    /// G: the segment's weight acts at the deformed centerline midpoint
    /// (eqs. 15-16).
    pub gravity: bool,
    /// F: the sensors' elastic tension (eq. 12) acts on the body.
    pub sensor_forces: bool,
    /// I: a linear interface spring in series with each path's components
    /// (eqs. 6-7, 14); off: component length = path length.
    pub interface: bool,
    /// The sensors' plastic pre-strain (eq. 11), part of the paper's F,
    /// separable for diagnosis. Off: `l_s0 = l_s,init`.
    pub sensor_plasticity: bool,
    /// The twist `alpha_max` is free (eq. 17d); off: `alpha_max = 0`, as in
    /// the previous model whose state was `(kx, ky)` only.
    pub twist: bool,
    /// The host's bending and axial resultants follow its hyperelastic law
    /// (strain stiffening, issue 8; [`host`](crate::host)); off: linear
    /// elastic `K_b`, `K_a` (eq. 17). Not part of the paper's model.
    pub strain_stiffening: bool,
}

impl Features {
    /// The paper's full model: C/G/F/I, sensor plasticity and twist on;
    /// strain stiffening (not in the paper) off.
    pub const ALL: Features = Features {
        compressibility: true,
        gravity: true,
        sensor_forces: true,
        interface: true,
        sensor_plasticity: true,
        twist: true,
        strain_stiffening: false,
    };
    /// The paper's previous model: no C/G/F/I, state `(kx, ky)` only.
    pub const PREVIOUS: Features = Features {
        compressibility: false,
        gravity: false,
        sensor_forces: false,
        interface: false,
        sensor_plasticity: false,
        twist: false,
        strain_stiffening: false,
    };
    /// Only C (with twist), the paper's "C feature".
    pub const C: Features = Features {
        compressibility: true,
        gravity: false,
        sensor_forces: false,
        interface: false,
        sensor_plasticity: false,
        twist: true,
        strain_stiffening: false,
    };

    /// A C/G/F/I combination of the paper's factorial study, with twist on
    /// (plasticity follows F).
    pub const fn combination(c: bool, g: bool, f: bool, i: bool) -> Features {
        Features {
            compressibility: c,
            gravity: g,
            sensor_forces: f,
            interface: i,
            sensor_plasticity: f,
            twist: true,
            strain_stiffening: false,
        }
    }
}

impl Default for Features {
    fn default() -> Self {
        Self::ALL
    }
}
