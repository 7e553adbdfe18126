"""tools/mjcf_compose.py: MJCF primitives united into one closed mesh."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from mjcf_compose import compose  # noqa: E402

RING = """<mujoco><worldbody><body name="root"><body name="ring" pos="1 0 0">
  <geom type="box" pos="-0.04 0 0" size="0.01 0.05 0.01"/>
  <geom type="box" pos="0.04 0 0" size="0.01 0.05 0.01"/>
  <geom type="box" pos="0 0.04 0" size="0.05 0.01 0.01" class="bar"/>
  <geom type="box" pos="0 -0.04 0" size="0.05 0.01 0.01" class="bar"/>
</body></body></worldbody></mujoco>"""


@pytest.fixture
def ring_file(tmp_path):
    path = tmp_path / "ring.xml"
    path.write_text(RING)
    return path


def test_four_boxes_make_one_closed_ring_of_genus_one(ring_file):
    mesh = compose(ring_file)
    assert mesh.is_volume and len(mesh.split()) == 1
    assert mesh.euler_number == 0  # genus 1
    np.testing.assert_allclose(mesh.extents, [0.1, 0.1, 0.02], atol=1e-6)
    np.testing.assert_allclose(mesh.bounds.mean(axis=0), [1.0, 0.0, 0.0], atol=1e-6)
    assert mesh.volume == pytest.approx(4 * 0.02 * 0.1 * 0.02 - 4 * 0.02 * 0.02 * 0.02, rel=1e-5)


def test_a_body_alone_is_in_its_own_frame_and_a_class_filters(ring_file):
    mesh = compose(ring_file, body="ring")
    np.testing.assert_allclose(mesh.bounds.mean(axis=0), 0.0, atol=1e-6)
    bars = compose(ring_file, geom_class="bar")
    assert len(bars.split()) == 2
    with pytest.raises(ValueError, match="no body"):
        compose(ring_file, body="missing")


@pytest.mark.parametrize("rotation", ['quat="0.7071068 0 0 0.7071068"',
                                      'axisangle="0 0 1 1.5707963"',
                                      'euler="0 0 1.5707963"'])
def test_every_orientation_form_turns_a_box_the_same_way(tmp_path, rotation):
    path = tmp_path / "box.xml"
    path.write_text(f'<mujoco><worldbody><geom type="box" size="0.3 0.1 0.05" {rotation}/>'
                    "</worldbody></mujoco>")
    np.testing.assert_allclose(compose(path).extents, [0.2, 0.6, 0.1], atol=1e-6)


def test_fromto_capsule_spans_its_ends(tmp_path):
    path = tmp_path / "cap.xml"
    path.write_text('<mujoco><worldbody><geom type="capsule" fromto="0 0 0 0 0 0.4" '
                    'size="0.02"/></worldbody></mujoco>')
    mesh = compose(path)
    np.testing.assert_allclose(mesh.bounds[:, 2], [-0.02, 0.42], atol=1e-6)
