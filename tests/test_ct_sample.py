"""The shipped real CT sample as a grain library."""

import numpy as np
import pytest

from sphidem.grains import library


@pytest.fixture(scope="module")
def grains():
    return library.ct_sample()


def test_splits_into_whole_grains(grains):
    seg = library.ct_sample_segmentation()
    # the README of the data: ~320 labels, ~120 whole interior grains, median ~1800 voxels
    assert 80 <= len(grains) <= 200
    assert len(seg.dropped_border) > 100
    # no kept grain touches the image border
    assert not any(g.touches_border for g in grains)
    counts = np.array([g.shape.voxel_count for g in grains])
    assert 1000 < np.median(counts) < 3000


def test_volume_matches_voxel_count_within_smoothing_shrink(grains):
    """|V/(N s³) − 1| below the shrink of an un-relevelled smoothing, 3σ²/R_eq² (R_eq in voxels).

    The re-levelled field removes that shrink to first order, so this bound is generous for
    round grains and meaningful for the smallest, most angular ones.
    """
    s = library.CT_SAMPLE_VOXEL_SIZE
    for g in grains:
        shape = g.shape
        req = shape.equivalent_radius / s
        ratio = shape.volume / (shape.voxel_count * s**3) - 1.0
        assert abs(ratio) <= 3 * shape.sigma**2 / req**2, (g.label, ratio, req)


def test_grains_are_in_principal_frame(grains):
    for g in grains[:20]:
        shape = g.shape
        # nodes on the surface, the body-frame centre of the nodes' area near the origin
        phi, _ = shape.phi_grad(shape.nodes)
        assert np.abs(phi).max() < 1e-3 * library.CT_SAMPLE_VOXEL_SIZE
        assert np.all(np.diff(shape.principal_moments) >= 0)
        assert np.linalg.det(shape.image_axes) == pytest.approx(1.0)
        # the inertia in image axes, rotated into the body axes, is diagonal
        body = shape.image_axes.T @ shape.image_inertia @ shape.image_axes
        np.testing.assert_allclose(body, np.diag(shape.principal_moments), atol=1e-9 * body.max())


def test_resampled_level_set_keeps_volume(grains):
    """Volume of φ_body > 0 on the resampled principal-frame grid ≈ the image-frame volume."""
    from sphidem.grains.levelset import heaviside

    for g in grains[:10]:
        sh = g.shape
        v = heaviside(sh.phi / sh.phi_spacing).sum() * sh.phi_spacing**3
        assert v == pytest.approx(sh.volume, rel=0.01)
