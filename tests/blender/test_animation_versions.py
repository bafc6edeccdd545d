"""animation.py against Blender's two action models, without Blender: stand-ins with the attributes each
version's Python API has (up to 4.3 Action.fcurves; 4.4+ slots and channel bags, 5.0 without
Action.fcurves). The module itself needs only numpy, so it is loaded from its file."""

import importlib.util
import pathlib
import sys
import types

import numpy as np
import pytest

ANIMATION = pathlib.Path(__file__).resolve().parents[2] / "addon" / "shape_manifold_addon" / "animation.py"


@pytest.fixture()
def animation(monkeypatch):
    extras = types.ModuleType("bpy_extras")
    extras.anim_utils = types.SimpleNamespace(action_get_channelbag_for_slot=lambda action, slot: action.bags.get(slot))
    monkeypatch.setitem(sys.modules, "bpy_extras", extras)
    spec = importlib.util.spec_from_file_location("animation_under_test", ANIMATION)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Points:
    def __init__(self):
        self.co, self.interpolation, self.count = None, None, 1

    def __len__(self):
        return self.count

    def add(self, count):
        self.count += count

    def foreach_set(self, name, values):
        setattr(self, name, np.asarray(values))


class FCurve:
    def __init__(self, data_path):
        self.data_path, self.keyframe_points = data_path, Points()

    def update(self):
        pass


class FCurves(list):
    def find(self, data_path):
        return next((f for f in self if f.data_path == data_path), None)


class Slot:
    def __init__(self, name):
        self.name = name


class Slots(list):
    def new(self, id_type, name):
        slot = Slot(f"{id_type}:{name}")
        self.append(slot)
        return slot


class LayeredAction:
    """4.4+ (5.0: no fcurves attribute): F-curves live in one channel bag per slot."""

    def __init__(self):
        self.slots, self.bags = Slots(), {}


class LayeredAnimData:
    def __init__(self, action, slot=None):
        self.action, self.action_slot = action, slot

    @property
    def action_suitable_slots(self):
        return [slot for slot in self.action.slots if slot.name.startswith("KEY:")]


class Key:
    """A shape-key datablock whose keyframe_insert keys into the slot assigned (as 4.4+ does)."""
    id_type = "KEY"
    name = "Key"

    def __init__(self, animation_data, names):
        self.animation_data = animation_data
        self.key_blocks = {name: types.SimpleNamespace(value=1.0, keyframe_insert=self._inserter(name)) for name in names}

    def _inserter(self, name):
        def keyframe_insert(prop, frame, group):
            anim = self.animation_data
            if anim.action_slot is None:
                raise RuntimeError("no slot assigned: the key would animate nothing")
            bag = anim.action.bags.setdefault(anim.action_slot, types.SimpleNamespace(fcurves=FCurves()))
            path = f'key_blocks["{name}"].{prop}'
            if bag.fcurves.find(path) is None:
                bag.fcurves.append(FCurve(path))
        return keyframe_insert


def pulses_of(animation, key, names):
    fcurves = animation.fcurves_of(key)
    return {name: fcurves.find(animation.value_path(name)).keyframe_points.co.reshape(-1, 2) for name in names}


def test_keys_an_action_assigned_without_a_slot(animation):
    action = LayeredAction()
    key = Key(LayeredAnimData(action), ["A", "B", "C"])
    animation.key_pulses(key, ["A", "B", "C"], [10, 11, 12])
    assert key.animation_data.action_slot is action.slots[0]
    pulses = pulses_of(animation, key, ["A", "B", "C"])
    assert np.array_equal(pulses["B"], [[10, 0], [11, 1], [12, 0]])
    assert np.array_equal(pulses["A"], [[10, 1], [11, 0]]) and np.array_equal(pulses["C"], [[11, 0], [12, 1]])   # ends hold


def test_reuses_the_suitable_slot_and_leaves_an_assigned_one(animation):
    action = LayeredAction()
    other, mine = action.slots.new("OBJECT", "Cube"), action.slots.new("KEY", "Key")
    key = Key(LayeredAnimData(action), ["A"])
    animation.ensure_slot(key)
    assert key.animation_data.action_slot is mine and len(action.slots) == 2
    key.animation_data.action_slot = other
    animation.ensure_slot(key)
    assert key.animation_data.action_slot is other


def test_removes_only_matching_fcurves_from_the_slot(animation):
    action = LayeredAction()
    key = Key(LayeredAnimData(action), ["A", "B"])
    animation.key_pulses(key, ["A", "B"], [1, 2])
    assert animation.remove_fcurves(key, lambda path: '"A"' in path) == 1
    assert [f.data_path for f in animation.fcurves_of(key)] == [animation.value_path("B")]


def test_no_slot_means_no_fcurves(animation):
    key = Key(LayeredAnimData(LayeredAction()), ["A"])
    assert animation.fcurves_of(key) is None
    assert animation.remove_fcurves(key, lambda path: True) == 0


def test_legacy_actions_hold_their_fcurves(animation):
    fcurves = FCurves([FCurve(animation.value_path("A"))])
    key = types.SimpleNamespace(animation_data=types.SimpleNamespace(action=types.SimpleNamespace(fcurves=fcurves)))
    assert animation.fcurves_of(key) is fcurves
    animation.ensure_slot(key)      # no slots before 4.4: nothing to do
    assert not hasattr(key.animation_data, "action_slot")
