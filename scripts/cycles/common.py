"""Scene building blocks in the project's axes (axes.py): render settings, the orthographic
camera at +z, the object, the world's env map, lamps, and rendering to a float EXR."""
import math
import os

import bpy

from axes import env_mapping, to_blender


def reset(size, samples, seed=0):
    """An empty scene rendered by Cycles on the CPU: size (w, h), `samples` per pixel, denoise
    off, Standard view transform (EXR values are scene-linear), transparent film (alpha is the
    object's coverage)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    s = bpy.context.scene
    s.render.engine = "CYCLES"
    s.cycles.device = "CPU"
    s.cycles.samples = samples
    s.cycles.use_denoising = False
    s.cycles.use_adaptive_sampling = False
    s.cycles.seed = seed
    s.cycles.max_bounces = 8
    s.cycles.sample_clamp_direct = 0.0
    s.cycles.sample_clamp_indirect = 0.0
    s.cycles.caustics_reflective = True
    s.cycles.caustics_refractive = True
    s.cycles.blur_glossy = 0.0
    s.render.resolution_x, s.render.resolution_y = size
    s.render.resolution_percentage = 100
    s.render.film_transparent = True
    s.render.threads_mode = "FIXED"
    s.render.threads = max(1, min(2, os.cpu_count() or 1))
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    s.view_settings.exposure = 0.0
    s.view_settings.gamma = 1.0
    s.render.image_settings.file_format = "OPEN_EXR"
    s.render.image_settings.color_depth = "32"
    s.render.image_settings.color_mode = "RGBA"
    s.render.use_persistent_data = True
    s.world = bpy.data.worlds.new("world")
    set_world_colour((0.0, 0.0, 0.0))
    return s


def camera(ortho_width, centre=(0.0, 0.0), distance=10.0, name="camera"):
    """The project's orthographic camera at +z looking along -z, `ortho_width` wide (project
    units), centred on project (cx, cy)."""
    cam = bpy.data.cameras.new(name)
    cam.type = "ORTHO"
    cam.ortho_scale = ortho_width
    cam.clip_start = 0.01
    cam.clip_end = 100.0
    obj = bpy.data.objects.new(name, cam)
    obj.location = to_blender((centre[0], centre[1], distance))
    obj.rotation_euler = (math.pi / 2.0, 0.0, 0.0)  # Blender camera looks along its -Z
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.scene.camera = obj
    return obj


def _empty_material(name):
    """A new node material holding only its output node: (material, tree, output)."""
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    return m, nt, nt.nodes.new("ShaderNodeOutputMaterial")


def material(name, albedo, roughness=0.5, specular=0.5, metallic=0.0, emission=None,
             strength=0.0):
    """Principled BSDF of `albedo`, or an emitter of colour `emission` and `strength`."""
    m, nt, out = _empty_material(name)
    if emission is not None:
        e = nt.nodes.new("ShaderNodeEmission")
        e.inputs["Color"].default_value = (*emission, 1.0)
        e.inputs["Strength"].default_value = strength
        nt.links.new(e.outputs[0], out.inputs["Surface"])
        return m
    p = nt.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Base Color"].default_value = (*albedo, 1.0)
    p.inputs["Roughness"].default_value = roughness
    p.inputs["Specular"].default_value = specular
    p.inputs["Metallic"].default_value = metallic
    nt.links.new(p.outputs[0], out.inputs["Surface"])
    return m


def mirror_material(name="chrome", roughness=0.0):
    """A chrome ball: a white Glossy BSDF, a perfect mirror at roughness 0 (a lamp shows in it
    only where camera rays hit the lamp, so lamps must be a few degrees wide), GGX above."""
    m, nt, out = _empty_material(name)
    g = nt.nodes.new("ShaderNodeBsdfGlossy")
    g.distribution = "SHARP" if roughness <= 0.0 else "GGX"
    g.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    g.inputs["Roughness"].default_value = roughness
    nt.links.new(g.outputs[0], out.inputs["Surface"])
    return m


def sphere(name, centre, radius, mat, segments=64):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=segments // 2,
                                         radius=radius, location=to_blender(centre))
    obj = bpy.context.active_object
    obj.name = name
    bpy.ops.object.shade_smooth()
    obj.data.materials.append(mat)
    return obj


def rectangle(name, corner, edge_u, edge_v, mat):
    """A one-sided quad with project corner and edges (its normal edge_u x edge_v)."""
    p0 = corner
    p1 = tuple(corner[k] + edge_u[k] for k in range(3))
    p2 = tuple(corner[k] + edge_u[k] + edge_v[k] for k in range(3))
    p3 = tuple(corner[k] + edge_v[k] for k in range(3))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([to_blender(p) for p in (p0, p1, p2, p3)], [], [(0, 1, 2, 3)])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.data.materials.append(mat)
    return obj


def the_object():
    """The object every scene relights: a glossy textured-looking sphere (Principled,
    roughness 0.35) with a smaller diffuse red sphere in front of it, which casts shadows and
    bounces light onto it (what an analytic convex renderer cannot do). Project units: the
    big sphere has radius 0.6 at the origin."""
    big = sphere("object_big", (0.0, 0.0, 0.0), 0.6,
                 material("object_big", (0.75, 0.7, 0.6), roughness=0.35, specular=0.5))
    small = sphere("object_small", (0.42, -0.38, 0.45), 0.22,
                   material("object_small", (0.7, 0.15, 0.1), roughness=0.8, specular=0.2))
    return [big, small]


def _world_background(strength):
    """The world's node tree emptied down to a Background node of `strength` feeding the
    output; returns (tree, background node)."""
    w = bpy.context.scene.world
    w.use_nodes = True
    nt = w.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputWorld")
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Strength"].default_value = strength
    nt.links.new(bg.outputs[0], out.inputs["Surface"])
    return nt, bg


def set_world_colour(rgb, strength=1.0):
    _, bg = _world_background(strength)
    bg.inputs["Color"].default_value = (*rgb, 1.0)


def set_world_envmap(path, rotation_rad):
    """The world lit by lat-long map `path` rotated by `rotation_rad` in the project's sense
    (axes.env_mapping), importance-sampled."""
    nt, bg = _world_background(1.0)
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    img = bpy.data.images.load(os.path.abspath(path), check_existing=True)
    img.colorspace_settings.name = "Non-Color"
    env.image = img
    env.interpolation = "Linear"
    env.projection = "EQUIRECTANGULAR"
    coords = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    scale, rot_z = env_mapping(rotation_rad)
    mapping.inputs["Scale"].default_value = scale
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, rot_z)
    nt.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs[0], env.inputs["Vector"])
    nt.links.new(env.outputs[0], bg.inputs["Color"])
    # AUTOMATIC importance map: MANUAL with the map's width left the truth 19% noisy at 256
    # samples on a small sun (1.2% with this).
    bpy.context.scene.world.cycles.sampling_method = "AUTOMATIC"


def sun(name, toward_light, strength=1.0, angle_deg=0.0, colour=(1.0, 1.0, 1.0)):
    """A sun lamp shining from project direction `toward_light` (from the object toward the
    light); strength 1 is irradiance 1 W/m^2 at normal incidence."""
    lamp = bpy.data.lights.new(name, "SUN")
    lamp.energy = strength
    lamp.angle = math.radians(angle_deg)
    lamp.color = colour
    obj = bpy.data.objects.new(name, lamp)
    bpy.context.scene.collection.objects.link(obj)
    d = to_blender(toward_light)
    # A sun shines along its local -Z: rotate -Z onto -d, i.e. +Z onto d.
    import mathutils
    obj.rotation_euler = mathutils.Vector(d).to_track_quat("Z", "Y").to_euler()
    return obj


def render_exr(path):
    s = bpy.context.scene
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    s.render.filepath = os.path.abspath(path)
    bpy.ops.render.render(write_still=True)


def show_only(objects_visible, all_objects):
    for o in all_objects:
        hide = o not in objects_visible
        o.hide_render = hide
