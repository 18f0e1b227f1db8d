"""Mirror balls as a perspective camera sees them, rendered by Blender Cycles (issue 19 item 4).

Usage: blender -b --factory-startup --python scripts/cycles/ball_views.py -- OUT_DIR
       [--size 320x240] [--samples 8] [--fovs 20,90] [--spots centre,edge,corner]

The camera sits at the origin looking along -z with +y up (Blender's default camera frame IS
the pipeline's camera frame, DESIGN.md "Conventions"), horizontal field of view from --fovs.
For every lens and spot a chrome ball (glossy, roughness 0, 70 % reflectance) is placed 10
units away along the ray through that spot (centre; edge: 75 % of the half width right;
corner: 70 % of the half width left, 60 % of the half height up), sized to 8 % of the field of
view, in a world of a dim sky/floor gradient times a coloured checker, lit by one small
emissive sphere (3 degrees across, invisible to the camera) 35 degrees off the ball's own view
axis, 200 ball radii away. Writes OUT_DIR/fov<F>_<spot>.exr (linear float) and
OUT_DIR/views.json: per image the fov, the ball centre and radius, the true direction from the
ball to the lamp (unit, camera frame) and the ball's image circle: the centre of the outline
ellipse (least squares) and its mean distance to the outline (what a geometric circle fit
to the outline gives, the circle a user or the detector would give).
"""
import json
import math
import os
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
out_dir = argv[0]
opts = {"--size": "320x240", "--samples": "8", "--fovs": "20,90", "--spots": "centre,edge,corner"}
for i in range(1, len(argv) - 1, 2):
    opts[argv[i]] = argv[i + 1]
W, H = (int(v) for v in opts["--size"].split("x"))
SAMPLES = int(opts["--samples"])
FOVS = [float(v) for v in opts["--fovs"].split(",")]
SPOTS = opts["--spots"].split(",")
os.makedirs(out_dir, exist_ok=True)


def norm(v):
    l = math.sqrt(sum(c * c for c in v))
    return [c / l for c in v]


def outline_circle(centre, radius, f):
    """Circle of the sphere's outline: Kasa centre of 360 outline points, mean polar radius."""
    d = math.sqrt(sum(c * c for c in centre))
    axis = [c / d for c in centre]
    alpha = math.asin(radius / d)
    # Two unit vectors orthogonal to the axis.
    a = [0, 1, 0] if abs(axis[1]) < 0.9 else [1, 0, 0]
    u = norm([axis[1] * a[2] - axis[2] * a[1], axis[2] * a[0] - axis[0] * a[2], axis[0] * a[1] - axis[1] * a[0]])
    v = [axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2], axis[0] * u[1] - axis[1] * u[0]]
    pts = []
    for k in range(360):
        t = 2 * math.pi * k / 360
        q = [math.cos(alpha) * axis[i] + math.sin(alpha) * (math.cos(t) * u[i] + math.sin(t) * v[i]) for i in range(3)]
        pts.append((W / 2 + f * q[0] / -q[2], H / 2 - f * q[1] / -q[2]))
    # Normal equations of x^2 + y^2 = a x + b y + c.
    S = [[0.0] * 3 for _ in range(3)]
    r = [0.0] * 3
    for x, y in pts:
        row = (x, y, 1.0)
        z = x * x + y * y
        for i in range(3):
            r[i] += row[i] * z
            for j in range(3):
                S[i][j] += row[i] * row[j]
    # Gaussian elimination.
    for i in range(3):
        p = S[i][i]
        for j in range(i + 1, 3):
            m = S[j][i] / p
            for k in range(3):
                S[j][k] -= m * S[i][k]
            r[j] -= m * r[i]
    sol = [0.0] * 3
    for i in (2, 1, 0):
        sol[i] = (r[i] - sum(S[i][k] * sol[k] for k in range(i + 1, 3))) / S[i][i]
    cx, cy = sol[0] / 2, sol[1] / 2

    def inside(x, y):
        q = norm([(x - W / 2) / f, -(y - H / 2) / f, -1.0])
        return sum(q[i] * axis[i] for i in range(3)) >= math.cos(alpha)

    total = 0.0
    for k in range(360):
        t = 2 * math.pi * (k + 0.5) / 360
        lo, hi = 0.0, float(W)
        for _ in range(50):
            m = 0.5 * (lo + hi)
            if inside(cx + m * math.cos(t), cy + m * math.sin(t)):
                lo = m
            else:
                hi = m
        total += lo
    return [cx, cy, total / 360]


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = SAMPLES
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 2
scene.render.resolution_x, scene.render.resolution_y = W, H
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.film_transparent = False
scene.view_settings.view_transform = "Standard"

# World: sky/floor gradient with coloured blocks, from the ray direction.
world = bpy.data.worlds.new("world")
scene.world = world
world.use_nodes = True
nt = world.node_tree
nt.nodes.clear()
coord = nt.nodes.new("ShaderNodeTexCoord")
sep = nt.nodes.new("ShaderNodeSeparateXYZ")
nt.links.new(coord.outputs["Generated"], sep.inputs[0])
ramp = nt.nodes.new("ShaderNodeValToRGB")
ramp.color_ramp.elements[0].position = 0.45
ramp.color_ramp.elements[0].color = (0.08, 0.06, 0.05, 1)
ramp.color_ramp.elements[1].position = 0.55
ramp.color_ramp.elements[1].color = (0.25, 0.3, 0.4, 1)
nt.links.new(sep.outputs["Y"], ramp.inputs[0])
checker = nt.nodes.new("ShaderNodeTexChecker")
checker.inputs["Scale"].default_value = 3.0
checker.inputs["Color1"].default_value = (1.6, 1.0, 0.6, 1)
checker.inputs["Color2"].default_value = (0.5, 0.7, 1.0, 1)
nt.links.new(coord.outputs["Generated"], checker.inputs["Vector"])
mix = nt.nodes.new("ShaderNodeMixRGB")
mix.blend_type = "MULTIPLY"
mix.inputs["Fac"].default_value = 1.0
nt.links.new(ramp.outputs["Color"], mix.inputs[1])
nt.links.new(checker.outputs["Color"], mix.inputs[2])
bg = nt.nodes.new("ShaderNodeBackground")
nt.links.new(mix.outputs["Color"], bg.inputs["Color"])
wout = nt.nodes.new("ShaderNodeOutputWorld")
nt.links.new(bg.outputs["Background"], wout.inputs["Surface"])

cam_data = bpy.data.cameras.new("cam")
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = (0, 0, 0)
cam.rotation_euler = (0, 0, 0)
cam_data.sensor_fit = "HORIZONTAL"

chrome = bpy.data.materials.new("chrome")
chrome.use_nodes = True
cn = chrome.node_tree
cn.nodes.clear()
glossy = cn.nodes.new("ShaderNodeBsdfGlossy")
glossy.inputs["Roughness"].default_value = 0.0
glossy.inputs["Color"].default_value = (0.7, 0.7, 0.7, 1)
mout = cn.nodes.new("ShaderNodeOutputMaterial")
cn.links.new(glossy.outputs[0], mout.inputs["Surface"])

lamp_mat = bpy.data.materials.new("lamp")
lamp_mat.use_nodes = True
ln = lamp_mat.node_tree
ln.nodes.clear()
em = ln.nodes.new("ShaderNodeEmission")
em.inputs["Strength"].default_value = 200.0
lout = ln.nodes.new("ShaderNodeOutputMaterial")
ln.links.new(em.outputs[0], lout.inputs["Surface"])

bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0)
ball = bpy.context.active_object
bpy.ops.object.shade_smooth()
ball.data.materials.append(chrome)
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
lamp = bpy.context.active_object
lamp.data.materials.append(lamp_mat)
lamp.visible_camera = False  # only its reflection in the ball is wanted

SPOT_UV = {"centre": (0.0, 0.0), "edge": (0.75, 0.0), "corner": (-0.7, 0.6)}
# Lamp directions from the ball, in the frame of the ball's own view axis (toward the camera
# = +z): tilted 35 degrees up and to the side, so the highlight is well inside the ball.
views = []
for fov in FOVS:
    cam_data.angle = math.radians(fov)
    f = 0.5 * W / math.tan(0.5 * math.radians(fov))
    for spot in SPOTS:
        u, v = SPOT_UV[spot]
        tx = math.tan(0.5 * math.radians(fov))
        direction = norm([u * tx, v * tx * H / W, -1.0])
        dist = 10.0
        centre = [dist * c for c in direction]
        radius = dist * math.sin(math.radians(0.08 * fov))
        ball.location = centre
        ball.scale = (radius, radius, radius)
        toward_cam = [-c for c in direction]
        # A light 35 deg from the ball's view axis (up-right), in camera coordinates.
        side = norm([toward_cam[2], 0.0, -toward_cam[0]]) if abs(toward_cam[0]) + abs(toward_cam[2]) > 1e-9 else [1, 0, 0]
        up = [toward_cam[1] * side[2] - toward_cam[2] * side[1], toward_cam[2] * side[0] - toward_cam[0] * side[2],
              toward_cam[0] * side[1] - toward_cam[1] * side[0]]
        if up[1] < 0:
            up = [-c for c in up]
        a = math.radians(35)
        light = norm([math.cos(a) * toward_cam[i] + math.sin(a) * (0.6 * side[i] + 0.8 * up[i]) for i in range(3)])
        lamp_dist = 200 * radius
        lamp_r = lamp_dist * math.tan(math.radians(1.5))
        lamp.location = [centre[i] + lamp_dist * light[i] for i in range(3)]
        lamp.scale = (lamp_r, lamp_r, lamp_r)
        name = f"fov{int(fov)}_{spot}"
        scene.render.filepath = os.path.join(out_dir, name + ".exr")
        bpy.ops.render.render(write_still=True)
        views.append({"image": name + ".exr", "fov_deg": fov, "spot": spot, "ball_centre": centre,
                      "ball_radius": radius, "light": light,
                      "off_axis_deg": math.degrees(math.acos(-direction[2])),
                      "circle": outline_circle(centre, radius, f)})
with open(os.path.join(out_dir, "views.json"), "w") as fh:
    json.dump({"width": W, "height": H, "views": views}, fh, indent=1)
