"""The real-UI test: a Blender window under Xvfb with simulated events (tests/blender/scripts/ui_test.py):

    xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup blend_examples/column.blend \
        --enable-event-simulate --python-exit-code 1 --python tests/blender/scripts/ui_test.py -- ...

Screenshots go to results/blender_tests/: the panel at the sidebar's default width (panel_*_default_width.png),
the F3 searches (search_*.png), path_editor.png with the overlay, baked_panel.png after a bake.
"""

import json
import shutil

import pytest

from conftest import REPOSITORY


@pytest.mark.ui
def test_path_editor_in_a_real_window(blender, results_dir, tmp_path):
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed (Debian package xvfb)")
    blender("ui_test.py", "--out", tmp_path / "ui.json", "--screenshots", results_dir,
            blend=REPOSITORY / "blend_examples" / "column.blend", background=False,
            prefix=("xvfb-run", "-a", "-s", "-screen 0 1600x900x24"), extra_args=("--enable-event-simulate",),
            timeout=240)
    result = json.loads((tmp_path / "ui.json").read_text())
    assert result["ok"], result.get("error")
    assert result["steps"] == ["built and editor opened from F3", "clicked", "slow preview responsive", "finished", "slow slider responsive", "slider preview gives way", "cancelled", "keyframe click, undo, redo, delete",
                               "keyframe moved", "undone", "long bake responsive, cancelled"]
    assert len(result["path"]) == 4
    for picture in ("panel_default_width", "panel_built_default_width", "panel_path_bake_default_width",
                    "search_manifold_build", "search_manifold_edit_path", "search_manifold_bake", "path_editor",
                    "path_editor_undo", "baked_panel"):
        assert (results_dir / f"{picture}.png").stat().st_size > 10000, picture
