"""Pixels in and out without numpy (Blender's Python has none): PNG 8/16-bit writing with zlib,
EXR reading through bpy. Rows are top-down here; Blender stores images bottom-up."""
import array
import os
import struct
import zlib


def write_png(path, width, height, channels, values, bits=8):
    """values: top-down row-major floats in [0, 1] (channels per pixel, 1 or 3)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    top = (1 << bits) - 1
    raw = bytearray()
    stride = width * channels
    for y in range(height):
        raw.append(0)
        row = values[y * stride:(y + 1) * stride]
        q = [int(min(1.0, max(0.0, v)) * top + 0.5) for v in row]
        if bits == 8:
            raw.extend(bytes(q))
        else:
            raw.extend(struct.pack(">%dH" % len(q), *q))
    colour = 0 if channels == 1 else 2

    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bits, colour, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 6))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def read_exr(path):
    """(width, height, rgba floats top-down) of a float EXR, through bpy."""
    import bpy
    img = bpy.data.images.load(path, check_existing=False)
    img.colorspace_settings.name = "Non-Color"
    w, h = img.size
    buf = array.array("f", [0.0]) * (w * h * 4)
    img.pixels.foreach_get(buf)
    bpy.data.images.remove(img)
    out = array.array("f", [0.0]) * (w * h * 4)
    row = w * 4
    for y in range(h):
        out[y * row:(y + 1) * row] = buf[(h - 1 - y) * row:(h - y) * row]
    return w, h, out


def write_exr(path, width, height, rgba):
    """Writes top-down RGBA floats as a float EXR through bpy."""
    import bpy
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    img = bpy.data.images.new("tmp_write", width, height, alpha=True, float_buffer=True)
    img.colorspace_settings.name = "Non-Color"
    rgba = array.array("f", rgba)
    buf = array.array("f", [0.0]) * (width * height * 4)
    row = width * 4
    for y in range(height):
        buf[(height - 1 - y) * row:(height - y) * row] = rgba[y * row:(y + 1) * row]
    img.pixels.foreach_set(buf)
    img.filepath_raw = path
    img.file_format = "OPEN_EXR"
    scene = bpy.context.scene
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    img.save_render(path, scene=scene)
    bpy.data.images.remove(img)
