//! Model features: the paper's factorial switches C/G/F/I (seed 000
//! section 4.1.1; spec section 6) and the effects added since.

use crate::state::State;

/// How the segment's weight enters the equilibrium (feature G).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum GravityModel {
    /// Seed 000 eqs. 15-16: the whole weight `m g` at the deformed
    /// centerline midpoint, its moment about the base and its force in
    /// the state map (spec section 5).
    #[default]
    Lumped,
    /// The weight distributed uniformly along the body, `m g / l_cyl` per
    /// metre, entering as the generalised force of its virtual work
    /// through the centerline kinematics ([`crate::gravity`]).
    Distributed,
}

/// Which physical effects the model includes.
///
/// With serde (feature `serde`) this is the model file's `[features]`
/// section: a missing switch takes its [`Default`] ([`Features::ALL`]),
/// an unknown one is refused.
///
/// The paper's previous model (Case et al. 2019) is [`Features::PREVIOUS`]:
/// none of C/G/F/I and a state of `(kx, ky)` only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Features {
    /// C: the centerline stretch `lambda` is free (eq. 17c); off: `lambda = 1`.
    pub compressibility: bool,
    /// G: the segment's weight acts on it (eqs. 15-16), in the form
    /// `gravity_model` names.
    pub gravity: bool,
    /// How G's weight enters: the seed's point weight at the deformed
    /// midpoint, or the weight distributed along the body by virtual work
    /// ([`crate::gravity`], issue 20). Default [`GravityModel::Lumped`].
    pub gravity_model: GravityModel,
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
        gravity_model: GravityModel::Lumped,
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
        gravity_model: GravityModel::Lumped,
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
        gravity_model: GravityModel::Lumped,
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
            gravity_model: GravityModel::Lumped,
        }
    }

    /// Which components of the state `(kx, ky, lambda, alpha_max)` are
    /// free. The one rule of pinning: compressibility (C) off pins
    /// `lambda`, twist off pins `alpha_max`, each at its straight value
    /// ([`State::STRAIGHT`]: 1 and 0 rad); the curvatures are always free.
    pub const fn free(&self) -> [bool; 4] {
        [true, true, self.compressibility, self.twist]
    }

    /// `q` with the components these features pin ([`Self::free`]) at
    /// their pinned values.
    pub const fn pin(&self, q: State) -> State {
        let free = self.free();
        let straight = State::STRAIGHT;
        State::new(
            q.kx,
            q.ky,
            if free[2] { q.lambda } else { straight.lambda },
            if free[3] {
                q.alpha_max
            } else {
                straight.alpha_max
            },
        )
    }
}

impl Default for Features {
    fn default() -> Self {
        Self::ALL
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinning_follows_compressibility_and_twist_only() {
        let q = State::new(3.0, -2.0, 0.9, 0.2);
        assert_eq!(Features::ALL.free(), [true; 4]);
        assert_eq!(Features::ALL.pin(q), q);
        assert_eq!(Features::PREVIOUS.free(), [true, true, false, false]);
        assert_eq!(Features::PREVIOUS.pin(q), State::new(3.0, -2.0, 1.0, 0.0));
        let no_twist = Features {
            twist: false,
            ..Features::ALL
        };
        assert_eq!(no_twist.pin(q), State::new(3.0, -2.0, 0.9, 0.0));
        // gravity, sensor forces, interface, plasticity and stiffening pin nothing
        let others = Features {
            compressibility: true,
            twist: true,
            ..Features::PREVIOUS
        };
        assert_eq!(others.free(), [true; 4]);
    }
}
