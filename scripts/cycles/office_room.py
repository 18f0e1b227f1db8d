"""The office room of kind: office, in project units (y up, camera at +z): a 6 x 3.5 x 7 box of
bouncing walls around the object, two windows (each a lower and an upper pane, so 'half open'
is the lower pane), an orange ceiling lamp, a torch (a small spot lamp) and a door gap that is
lit in every condition. conditions() lists the seven conditions and which emitters they use."""
import math

import bpy

import common
from axes import angles, to_blender

ROOM = {"x": (-3.0, 3.0), "y": (-1.2, 2.3), "z": (-3.0, 4.0)}

# Emitters: name -> (corner, edge_u, edge_v, colour, strength); normals face into the room.
EMITTERS = {
    "right_lower": ((2.99, 0.0, 0.5), (0.0, 0.0, -2.0), (0.0, 0.9, 0.0), (0.75, 0.85, 1.0), 6.0),
    "right_upper": ((2.99, 0.9, 0.5), (0.0, 0.0, -2.0), (0.0, 0.9, 0.0), (0.75, 0.85, 1.0), 6.0),
    "left_lower": ((-2.99, 0.2, -0.5), (0.0, 0.0, 2.0), (0.0, 0.7, 0.0), (1.0, 0.95, 0.88), 4.0),
    "left_upper": ((-2.99, 0.9, -0.5), (0.0, 0.0, 2.0), (0.0, 0.7, 0.0), (1.0, 0.95, 0.88), 4.0),
    "ceiling_lamp": ((0.25, 2.29, 0.75), (0.5, 0.0, 0.0), (0.0, 0.0, 0.5), (1.0, 0.55, 0.25),
                     40.0),
    "door_gap": ((-1.96, -1.2, 3.99), (-0.06, 0.0, 0.0), (0.0, 2.1, 0.0), (1.0, 0.9, 0.8), 25.0),
}
TORCH = {"position": (-1.6, 0.7, 2.4), "power": 60.0, "radius": 0.04, "colour": (1.0, 1.0, 0.95)}

# id -> (emitters on besides the door gap, torch on, role, overlap_of, tinted, description)
CONDITIONS = [
    ("right_window_full", ["right_lower", "right_upper"], False, "reference",
     "right_window_half", False, "right window fully open"),
    ("right_window_half", ["right_lower"], False, "normal", None, False,
     "right window, lower half open"),
    ("left_window_full", ["left_lower", "left_upper"], False, "normal", "left_window_half",
     False, "left window fully open"),
    ("left_window_half", ["left_lower"], False, "normal", None, False,
     "left window, lower half open"),
    ("ceiling_lamp", ["ceiling_lamp"], False, "normal", None, True, "orange ceiling lamp"),
    ("torch", [], True, "normal", None, False, "hand torch, front left"),
    ("dark_room", [], False, "dark_room", None, False, "everything off but the door gap"),
]


def build():
    """Builds the room; returns (walls, emitter objects by name, torch object)."""
    wall = common.material("wall", (0.62, 0.6, 0.56), roughness=0.9, specular=0.1)
    (x0, x1), (y0, y1), (z0, z1) = ROOM["x"], ROOM["y"], ROOM["z"]
    walls = [
        common.rectangle("floor", (x0, y0, z0), (0, 0, z1 - z0), (x1 - x0, 0, 0), wall),
        common.rectangle("ceiling", (x0, y1, z0), (x1 - x0, 0, 0), (0, 0, z1 - z0), wall),
        common.rectangle("back", (x0, y0, z0), (x1 - x0, 0, 0), (0, y1 - y0, 0), wall),
        common.rectangle("front", (x0, y0, z1), (0, y1 - y0, 0), (x1 - x0, 0, 0), wall),
        common.rectangle("left", (x0, y0, z0), (0, y1 - y0, 0), (0, 0, z1 - z0), wall),
        common.rectangle("right", (x1, y0, z0), (0, 0, z1 - z0), (0, y1 - y0, 0), wall),
    ]
    emitters = {}
    for name, (corner, eu, ev, colour, strength) in EMITTERS.items():
        m = common.material("em_" + name, None, emission=colour, strength=strength)
        emitters[name] = common.rectangle(name, corner, eu, ev, m)
    lamp = bpy.data.lights.new("torch", "SPOT")
    lamp.energy = TORCH["power"]
    lamp.shadow_soft_size = TORCH["radius"]
    lamp.spot_size = math.radians(50.0)
    lamp.spot_blend = 0.3
    lamp.color = TORCH["colour"]
    torch = bpy.data.objects.new("torch", lamp)
    torch.location = to_blender(TORCH["position"])
    import mathutils
    back = mathutils.Vector(to_blender(TORCH["position"]))  # spot shines along its -Z
    torch.rotation_euler = back.to_track_quat("Z", "Y").to_euler()
    bpy.context.scene.collection.objects.link(torch)
    return walls, emitters, torch


def emitter_points(name, steps=8):
    corner, eu, ev, _, _ = EMITTERS[name]
    return [tuple(corner[k] + eu[k] * a / steps + ev[k] * b / steps for k in range(3))
            for a in range(steps + 1) for b in range(steps + 1)]


def light_directions(cid):
    """Where a user would click the condition's light in the unwrapped probe: (theta, phi)
    degrees of each emitter's centre (the torch's position; the dark room's door gap)."""
    for c in CONDITIONS:
        if c[0] != cid:
            continue
        names = c[1] or ([] if c[2] else ["door_gap"])
        pts = []
        for n in names:
            corner, eu, ev, _, _ = EMITTERS[n]
            pts.append(tuple(corner[k] + 0.5 * eu[k] + 0.5 * ev[k] for k in range(3)))
        if c[2]:
            pts.append(TORCH["position"])
        if names and len(names) == 2:  # one light per window: its centre
            pts = [tuple(0.5 * (pts[0][k] + pts[1][k]) for k in range(3))]
        return [tuple(math.degrees(v) for v in angles(p)) for p in pts]
    raise KeyError(cid)


def mask_box(cid, pad_deg):
    """The (theta0, theta1, phi0, phi1) degree box a user would draw around the condition's
    light on the unwrapped probe, `pad_deg` beyond what it covers; None for the dark room."""
    for c in CONDITIONS:
        if c[0] != cid:
            continue
        pts = []
        for n in c[1]:
            pts += emitter_points(n)
        if c[2]:
            pts.append(TORCH["position"])
        if not pts:
            return None
        a = [angles(p) for p in pts]
        th = [math.degrees(t) for t, _ in a]
        ph = [math.degrees(p) for _, p in a]
        pad_t = pad_deg + (2.0 if len(pts) == 1 else 0.0)
        return (min(th) - pad_t, max(th) + pad_t, min(ph) - pad_t, max(ph) + pad_t)
    raise KeyError(cid)
