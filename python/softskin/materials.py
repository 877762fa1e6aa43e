"""Hyperelastic laws of the host silicones (``softskin_core::materials``).

>>> import softskin.materials as sm
>>> m = sm.preset("dragonskin10")
>>> m.law, round(m.e0)
('Yeoh', 216000)
>>> m.uniaxial_stress([1.0, 1.5])  # nominal stress, Pa  # doctest: +SKIP

Every law is incompressible and isotropic. The stresses are nominal (first
Piola-Kirchhoff, force per undeformed area, Pa) in the three standard tests:
uniaxial ``(l, l^-1/2, l^-1/2)``, equibiaxial ``(l, l, l^-2)`` (per loaded
direction) and planar / pure shear ``(l, 1, 1/l)``. ``stretch`` is a float
(a float is returned) or anything ``numpy.asarray`` takes (an array of the
same shape is returned). A stretch that is not finite and positive, or an
unknown mode, is a ``ValueError``.
"""

from __future__ import annotations

from typing import List

from ._softskin import Material, material_names, material_preset

__all__ = ["Material", "names", "preset"]


def preset(name: str) -> Material:
    """The preset material ``name`` (ASCII case ignored; see :func:`names`)."""
    return material_preset(name)


def names() -> List[str]:
    """The material presets' names: ecoflex0050, dragonskin10, ..."""
    return material_names()
