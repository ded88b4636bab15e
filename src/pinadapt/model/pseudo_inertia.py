r"""Physical consistency of inertial parameters: the pseudo-inertia and its log-Cholesky chart.

A body's 10 standard parameters :math:`\pi = (m, h, I)` (mass [kg], first moment
:math:`h = m c` [kg·m], rotational inertia about the frame origin [kg·m²], in Pinocchio's order
``m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz``) map linearly and one-to-one onto the 4 x 4
symmetric *pseudo-inertia*

.. math:: J(\pi) = \begin{bmatrix} \Sigma & h \\ h^T & m \end{bmatrix}, \qquad
   \Sigma = \tfrac12 \operatorname{tr}(I)\,\mathbf 1 - I
   = \int \rho(x)\, x x^T \,\mathrm dV ,

with inverse :math:`I = \operatorname{tr}(\Sigma)\,\mathbf 1 - \Sigma`. The parameters are those
of a rigid body with a positive mass density exactly when :math:`J \succeq 0`; :math:`J \succ 0`
(*physically consistent*, as used here) excludes the degenerate bodies (point masses, rods,
plates) on the boundary (P. M. Wensing, S. Kim and J.-J. E. Slotine, "Linear matrix inequalities
for physically consistent inertial parameter identification: a statistical perspective on the
mass distribution", IEEE Robotics and Automation Letters 3(1), 2018). A rigid displacement
:math:`T = [R, p; 0, 1]` acts by congruence, :math:`J' = T J T^T`.

Every :math:`J \succ 0` is :math:`L L^T` for one lower-triangular :math:`L` with a positive
diagonal; its *log-Cholesky* coordinates :math:`z \in \mathbb R^{10}` (the logarithms of the
diagonal, then the strictly lower entries row by row) range over all of :math:`\mathbb R^{10}`,
so an estimate integrated in :math:`z` cannot leave the physical set (Z. Lin, "Riemannian
geometry of symmetric positive definite matrices via Cholesky decomposition", SIAM J. Matrix
Anal. Appl. 40(4), 2019; C. Rucker and P. M. Wensing, "Smooth parameterization of rigid-body
inertia", IEEE RA-L 7(2), 2022).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..exceptions import DimensionError

#: Index pairs (row, column) of the strictly lower entries of a 4 x 4 matrix, row by row.
_LOWER = np.tril_indices(4, -1)
_DIAGONAL = np.arange(4)
#: :math:`\Phi(S) = ` ``S * _PHI_MASK``: the strictly lower part and half the diagonal.
_PHI_MASK = np.tril(np.ones((4, 4)), -1) + 0.5 * np.eye(4)
#: Positions of Ixx, Ixy, Iyy, Ixz, Iyz, Izz in the 3 x 3 inertia (Pinocchio's order).
_INERTIA_ROWS = np.array([0, 0, 1, 0, 1, 2])
_INERTIA_COLS = np.array([0, 1, 1, 2, 2, 2])


def _as_parameters(pi: ArrayLike) -> FloatArray:
    array = np.asarray(pi, dtype=float)
    if array.shape[-1:] != (10,):
        raise DimensionError("standard parameters (10 per body)", (10,), array.shape)
    return array


def inertia_matrix(pi: ArrayLike) -> FloatArray:
    """The rotational inertia about the origin, :math:`I` (``... x 3 x 3``) [kg·m²]."""
    p = _as_parameters(pi)
    inertia = np.zeros((*p.shape[:-1], 3, 3))
    inertia[..., _INERTIA_ROWS, _INERTIA_COLS] = p[..., 4:]
    inertia[..., _INERTIA_COLS, _INERTIA_ROWS] = p[..., 4:]
    return inertia


def _basis() -> FloatArray:
    """:math:`J(e_a)` for the 10 unit parameter vectors, ``10 x 4 x 4``."""
    basis = np.zeros((10, 4, 4))
    basis[0, 3, 3] = 1.0
    for k in range(3):
        basis[1 + k, k, 3] = basis[1 + k, 3, k] = 1.0
    for a, (i, j) in enumerate(zip(_INERTIA_ROWS, _INERTIA_COLS, strict=True)):
        unit = np.zeros((3, 3))
        unit[i, j] = unit[j, i] = 1.0
        basis[4 + a, :3, :3] = 0.5 * np.trace(unit) * np.eye(3) - unit
    return basis


#: :math:`J(e_a)` for the 10 unit parameter vectors: the basis of the linear map, ``10 x 4 x 4``.
PSEUDO_INERTIA_BASIS: FloatArray = _basis()
#: The basis flattened, ``10 x 16``: row :math:`a` is :math:`J(e_a)` read row by row.
FLAT_BASIS = PSEUDO_INERTIA_BASIS.reshape(10, 16)
#: Left inverse of the flattened basis: exact on symmetric matrices (which the basis spans).
FLAT_INVERSE = np.linalg.pinv(FLAT_BASIS)


def pseudo_inertia(pi: ArrayLike) -> FloatArray:
    """:math:`J(\\pi)` of one body (shape 10) or of many (shape ``... x 10``): ``... x 4 x 4``."""
    p = _as_parameters(pi)
    return np.asarray((p @ FLAT_BASIS).reshape(*p.shape[:-1], 4, 4))


def standard_from_pseudo_inertia(J: ArrayLike) -> FloatArray:
    """The inverse of :func:`pseudo_inertia`: ``... x 4 x 4`` (symmetric part) to ``... x 10``."""
    matrix = np.asarray(J, dtype=float)
    if matrix.shape[-2:] != (4, 4):
        raise DimensionError("pseudo-inertia", (4, 4), matrix.shape)
    return np.asarray(matrix.reshape(*matrix.shape[:-2], 16) @ FLAT_INVERSE)


def log_det_metric(J_inverse: FloatArray) -> FloatArray:
    """The Hessian of :math:`-\\log\\det J(\\pi)` in :math:`\\pi`, from :math:`K = J^{-1}`.

    :math:`H_{ab} = \\operatorname{tr}(K E_a K E_b)`, ``... x 10 x 10``.
    """
    K = np.asarray(J_inverse, dtype=float)
    kron = np.einsum("...ij,...kl->...ikjl", K, K).reshape(*K.shape[:-2], 16, 16)
    return np.asarray(FLAT_BASIS @ kron @ FLAT_BASIS.T)


def smallest_eigenvalue(pi: ArrayLike) -> FloatArray:
    """Smallest eigenvalue of :math:`J(\\pi)` per body: > 0 iff physically consistent."""
    return np.asarray(np.linalg.eigvalsh(pseudo_inertia(pi))[..., 0])


def is_physically_consistent(pi: ArrayLike) -> bool:
    """Whether every body in ``pi`` (shape 10 or ``... x 10``) has :math:`J(\\pi) \\succ 0`."""
    return bool(np.all(smallest_eigenvalue(pi) > 0.0))


def inconsistent_bodies(theta: ArrayLike, bodies: Sequence[tuple[str, slice]]) -> list[str]:
    """Names of the bodies of ``theta`` whose :math:`J` is not positive definite.

    ``bodies`` gives each body's name and the slice of its 10 parameters.
    """
    vector = np.asarray(theta, dtype=float)
    return [name for name, cut in bodies if not is_physically_consistent(vector[cut])]


def consistent_fraction(theta_rows: ArrayLike, bodies: Sequence[tuple[str, slice]]) -> float:
    """Share of the rows of ``theta_rows`` at which every body is consistent (``nan``: no rows).

    Consistent: :math:`J \\succ 0` (one estimate per row).

    Args:
        theta_rows: Estimates, ``rows x p``.
        bodies: ``(name, slice)`` of each body's 10 standard parameters in a row.
    """
    rows = np.atleast_2d(np.asarray(theta_rows, dtype=float))
    if rows.shape[0] == 0:
        return float("nan")
    good = np.ones(rows.shape[0], dtype=bool)
    for _, cut in bodies:
        good &= smallest_eigenvalue(rows[:, cut]) > 0.0
    return float(np.mean(good))


# ----------------------------------------------------------------------- log-Cholesky chart
def log_cholesky(J: ArrayLike) -> FloatArray:
    """The log-Cholesky coordinates ``... x 10`` of positive definite ``... x 4 x 4`` matrices.

    Raises:
        numpy.linalg.LinAlgError: A matrix is not positive definite.
    """
    L = np.linalg.cholesky(np.asarray(J, dtype=float))
    return np.concatenate((np.log(L[..., _DIAGONAL, _DIAGONAL]), L[..., _LOWER[0], _LOWER[1]]), -1)


def cholesky_factor(z: ArrayLike) -> FloatArray:
    """The lower-triangular :math:`L` (positive diagonal) of log-Cholesky coordinates ``z``."""
    coordinates = np.asarray(z, dtype=float)
    L = np.zeros((*coordinates.shape[:-1], 4, 4))
    L[..., _DIAGONAL, _DIAGONAL] = np.exp(coordinates[..., :4])
    L[..., _LOWER[0], _LOWER[1]] = coordinates[..., 4:]
    return L


def from_log_cholesky(z: ArrayLike) -> FloatArray:
    """The standard parameters of log-Cholesky coordinates: :math:`\\pi(J = L L^T)`."""
    L = cholesky_factor(z)
    return standard_from_pseudo_inertia(L @ np.swapaxes(L, -1, -2))


def log_cholesky_rate(
    L: FloatArray, pi_dot: FloatArray, L_inverse: FloatArray | None = None
) -> FloatArray:
    """:math:`\\dot z` that moves :math:`J = L L^T` at the rate :math:`\\dot J = J(\\dot\\pi)`.

    With :math:`S = L^{-1} \\dot J L^{-T}` and :math:`\\Phi(S)` its strictly lower part plus half
    its diagonal, :math:`\\dot L = L\\,\\Phi(S)` (the unique lower-triangular solution of
    :math:`\\dot L L^T + L \\dot L^T = \\dot J`), so the log-diagonal moves at
    :math:`\\Phi(S)_{ii}` and the strictly lower entries at :math:`\\dot L_{ij}`.

    Args:
        L: Cholesky factors, ``... x 4 x 4``.
        pi_dot: Parameter rates, ``... x 10``.
        L_inverse: :math:`L^{-1}`, if at hand.
    """
    inverse = np.linalg.inv(L) if L_inverse is None else L_inverse
    S = inverse @ pseudo_inertia(pi_dot) @ np.swapaxes(inverse, -1, -2)
    phi = S * _PHI_MASK
    L_dot = L @ phi
    return np.concatenate(
        (phi[..., _DIAGONAL, _DIAGONAL], L_dot[..., _LOWER[0], _LOWER[1]]), axis=-1
    )
