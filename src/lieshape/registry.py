"""The names of every kind of method, each with a one-line description: one registry per kind.

The command line (``choices`` and ``--help``), the browser app's dropdowns, the benchmarks and the comparisons all
read their method names from here, and the code that implements a kind validates against its registry, so the lists
cannot disagree. A comparison or benchmark that runs only some methods names them with ``Registry.subset``, which
refuses a name that is not registered. The registries hold names and descriptions only, not the implementations:
this module imports nothing of lieshape but its errors, so building the command line's parser stays cheap and every
layer may read it. What turns a name into an object: ``affine.interpolate.interpolate_maps``,
``meshes.methods.interpolation``, ``meshes.reconstruct.make_reconstructor``, ``transfer.make_transfer``, and for
deformation ``lieshape deform`` (``deform.deformer.Deformer``: lie, lie-refined; ``deform.arap.ArapDeformer``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from .errors import LieshapeError

__all__ = [
    "AFFINE_INTERPOLATION",
    "CORRESPONDENCE",
    "DEFAULT_HANDLE_WEIGHTS",
    "DEFAULT_MESH_INTERPOLATION",
    "DEFORMATION",
    "HANDLE_COLORS",
    "MESH_COLOR",
    "HANDLE_WEIGHTS",
    "MESH_INTERPOLATION",
    "RECONSTRUCTION",
    "TRANSFER",
    "Registry",
]


class Registry(Mapping[str, str]):
    """Method names of one kind, in the order they are offered, mapped to one-line descriptions.

    >>> r = Registry("example", "method", {"a": "the first", "b": "the second"})
    >>> r.names, r["b"], r.subset("b")
    (('a', 'b'), 'the second', ('b',))
    >>> r.check("c")
    Traceback (most recent call last):
    ...
    lieshape.errors.LieshapeError: unknown method 'c'; choose one of a, b
    """

    def __init__(self, kind: str, noun: str, methods: dict[str, str]):
        self.kind = kind  # what the methods do, e.g. "mesh interpolation"
        self.noun = noun  # what one name is called in messages, e.g. "method"
        self._methods = dict(methods)

    def __getitem__(self, name: str) -> str:
        return self._methods[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._methods)

    def __len__(self) -> int:
        return len(self._methods)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, {self.names!r})"

    @property
    def names(self) -> tuple[str, ...]:
        """The registered names, in order."""
        return tuple(self._methods)

    def check(self, name: str, among: tuple[str, ...] | None = None) -> str:
        """``name`` when it is registered (and in ``among``, when given), else LieshapeError naming the choices."""
        allowed = self.names if among is None else among
        if name not in allowed:
            raise LieshapeError(f"unknown {self.noun} {name!r}; choose one of {', '.join(allowed)}")
        return name

    def subset(self, *names: str) -> tuple[str, ...]:
        """The given registered names as a tuple, for a caller that offers or runs only these; LieshapeError for a
        name that is not registered."""
        for name in names:
            self.check(name)
        return names

    def help(self) -> str:
        """``name: description`` for every method, one string (for ``--help``)."""
        return "; ".join(f"{name}: {text}" for name, text in self._methods.items())


AFFINE_INTERPOLATION = Registry(
    "affine interpolation",
    "method",
    {
        "lie": "the Lie-group path (eq. 2.2 / 2.4), defined for every map",
        "polar": "L = Q S: quaternion slerp of Q, S and d linear (Shoemake & Duff 1992)",
        "sumner": "L = Q S: Q's rotation vector, S and d linear (Sumner et al. 2005)",
        "alexa": "expm((1 - t) logm T0 + t logm T1) (Alexa 2002); NaN for negative real eigenvalues",
        "sam": "steady affine motion (T1 T0^-1)^t T0 (Rossignac & Vinacua 2011); NaN for negative real eigenvalues",
    },
)

MESH_INTERPOLATION = Registry(
    "mesh interpolation",
    "method",
    {
        "lie-adaptive": "lie-winding where the elements' paths fit together, linear corners where they do not "
        "(folds, crumples); the default",
        "lie-winding": "multi-turn twists and large bends: windings unwrapped over the dual graph (beyond the thesis)",
        "lie-spline": "C1 spline through K >= 2 keyframes in M^n (sec. 2.4.1); with two keys the lie-winding path",
        "lie": "the geodesic of M^n (Alg. 5), principal log per element",
        "lie-unwrap": "as lie, rotation angles unwrapped over the dual graph (rotations past pi)",
        "lie-segmented": "Alg. 6 with the rotation test, lie-unwrap pieces and chained stitching",
        "lie-segmented-thesis": "Alg. 6 as published (normal test, lie pieces, stitched to the base)",
        "linear": "linear vertex blending (1 - t) V0 + t V1, the baseline",
        "lie-bodies": "Lie bodies (Freifeld & Black 2012): no element translations, centroid blended linearly",
    },
)

#: The in-between method of ``lieshape interpolate``, ``meshes.methods.interpolation``, the batch job and the browser
#: app when none is named.
DEFAULT_MESH_INTERPOLATION = MESH_INTERPOLATION.check("lie-adaptive")

RECONSTRUCTION = Registry(
    "reconstruction",
    "reconstruction",
    {
        "poisson": "per-element gradients matched (cotangent Laplacian, factored once); the default",
        "ls": "the thesis' least squares (sec. 3.3.1): a weighted average of the corners per vertex",
    },
)

DEFORMATION = Registry(
    "handle deformation",
    "method",
    {
        "lie": "Alg. 1: handle tangents blended by the weights, exp, Poisson (real time)",
        "lie-refined": "Alg. 1, then rotations re-estimated from the mesh and reconstructed again (beyond the thesis)",
        "arap": "libigl's as-rigid-as-possible deformation on the same handle vertices (the baseline)",
    },
)

HANDLE_WEIGHTS = Registry(
    "handle weights on the dual graph",
    "weights",
    {
        "bbw": "bounded biharmonic weights (Jacobson et al. 2011), the thesis' choice; a QP coupled over handles",
        "biharmonic": "unconstrained biharmonic weights: one factorisation, fast to set up; may leave [0, 1]",
    },
)

#: The handle weights of ``lieshape deform``, ``Deformer`` and the browser app when none are named (one default for
#: all: a handle set posed in the app deforms the same way on the command line).
DEFAULT_HANDLE_WEIGHTS = HANDLE_WEIGHTS.check("bbw")

#: Handle k's colour wherever handles are drawn (``lieshape render`` / ``--preview``, the browser app, the demo page),
#: so that one handle looks alike in each; handle k uses entry k modulo the length.
HANDLE_COLORS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#17becf", "#e377c2", "#8c564b", "#bcbd22", "#ff7f0e")
#: The colour of a mesh's faces that belong to no handle, in renders and the app.
MESH_COLOR = "#d9c6a5"

TRANSFER = Registry(
    "deformation transfer",
    "method",
    {
        "lie": "Alg. 3-4: each element's deformation carried in its own frame, M_Q1 = exp(log(M_P1 M_P0^-1)) M_Q0",
        "sumner": "Sumner & Popovic 2004: deformation gradients matched in world coordinates (the baseline)",
        "rotation-only": "as lie with only the SE(3) part of the tangent: the target keeps its shear and scale",
    },
)

CORRESPONDENCE = Registry(
    "dense face correspondence from markers",
    "correspondence",
    {
        "weights": "Alg. 4: faces matched by their marker weights on both dual graphs (the thesis)",
        "closest-point": "Sumner & Popovic 2004 sec. 5: the source registered onto the target by the markers and "
        "closest valid points, then compatible triangles paired by centroid in both directions",
    },
)
