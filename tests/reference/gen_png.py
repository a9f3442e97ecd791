#!/usr/bin/python3
"""Reference PNG files for tests/io/test_png.cpp, encoded by Pillow (an independent encoder).

Run with Debian's interpreter (python3-pil, python3-numpy):
    /usr/bin/python3 tests/reference/gen_png.py > tests/reference/png_reference.hpp

Each case is a small random image saved by Pillow in one PNG mode (1-bit, 2/4/8/16-bit gray,
gray + alpha, RGB, RGBA, palette with transparency, and the five row filters that Pillow's
adaptive filtering picks), emitted as its exact bytes together with the 8-bit gray value every
pixel must decode to under mbk's documented reduction (Rec. 601 luma with integer rounding,
16-bit by the high byte, alpha multiplied in).
"""
import io

import numpy as np
from PIL import Image

rng = np.random.default_rng(20261213)


def luma(r, g, b):
    return (299 * r + 587 * g + 114 * b + 500) // 1000


def mul_alpha(g, a):
    return (g * a + 127) // 255


def png_bytes(img, **kw):
    buf = io.BytesIO()
    img.save(buf, format="PNG", **kw)
    return buf.getvalue()


def c_bytes(name, data):
    out = [f"inline constexpr unsigned char {name}[] = {{"]
    for i in range(0, len(data), 20):
        out.append("    " + ", ".join(f"0x{b:02x}" for b in data[i:i + 20]) + ",")
    out.append("};")
    return "\n".join(out)


def c_gray(name, gray):
    vals = [str(int(v)) for v in np.asarray(gray).ravel()]
    out = [f"inline constexpr unsigned char {name}[] = {{"]
    for i in range(0, len(vals), 24):
        out.append("    " + ", ".join(vals[i:i + 24]) + ",")
    out.append("};")
    return "\n".join(out)


cases = []
w, h = 13, 7  # odd sizes exercise partial bytes of low bit depths

bits = rng.integers(0, 2, (h, w)).astype(np.uint8)
cases.append(("mode_1", Image.fromarray(bits * 255).convert("1"), bits * 255))

for depth in (2, 4):
    levels = (1 << depth) - 1
    v = rng.integers(0, levels + 1, (h, w))
    img = Image.fromarray((v * (255 // levels)).astype(np.uint8), "L")
    data = png_bytes(img, bits=depth)
    cases.append((f"gray_{depth}bit", data, v * 255 // levels))

g8 = rng.integers(0, 256, (h, w)).astype(np.uint8)
cases.append(("gray_8bit", Image.fromarray(g8, "L"), g8))

g16 = rng.integers(0, 65536, (h, w)).astype(np.uint16)
cases.append(("gray_16bit", Image.fromarray(g16.astype(np.int32), "I").convert("I;16"), g16 >> 8))

la = rng.integers(0, 256, (h, w, 2)).astype(np.uint8)
cases.append(("gray_alpha", Image.fromarray(la, "LA"), mul_alpha(la[..., 0].astype(int), la[..., 1].astype(int))))

rgb = rng.integers(0, 256, (h, w, 3)).astype(np.uint8)
cases.append(("rgb_8bit", Image.fromarray(rgb, "RGB"),
              luma(rgb[..., 0].astype(int), rgb[..., 1].astype(int), rgb[..., 2].astype(int))))

rgba = rng.integers(0, 256, (h, w, 4)).astype(np.uint8)
cases.append(("rgba_8bit", Image.fromarray(rgba, "RGBA"),
              mul_alpha(luma(rgba[..., 0].astype(int), rgba[..., 1].astype(int), rgba[..., 2].astype(int)),
                        rgba[..., 3].astype(int))))

pal = rng.integers(0, 256, (16, 3))
idx = rng.integers(0, 16, (h, w)).astype(np.uint8)
pimg = Image.fromarray(idx, "P")
pimg.putpalette([int(c) for c in pal.ravel()])
trns = bytes(int(a) for a in rng.integers(0, 256, 16))
alpha = np.frombuffer(trns, dtype=np.uint8).astype(int)
pal_gray = luma(pal[:, 0], pal[:, 1], pal[:, 2])
cases.append(("palette_trns", png_bytes(pimg, transparency=trns), mul_alpha(pal_gray[idx], alpha[idx])))

# A larger smooth image makes Pillow's adaptive filtering use the sub/up/average/Paeth filters.
yy, xx = np.mgrid[0:48, 0:64]
smooth = ((np.sin(xx / 5.0) + np.cos(yy / 7.0)) * 60 + 128 + rng.normal(0, 3, xx.shape)).clip(0, 255).astype(np.uint8)
smooth_rgb = np.stack([smooth, np.roll(smooth, 3, axis=1), 255 - smooth], axis=-1)
cases.append(("filtered_rgb", Image.fromarray(smooth_rgb, "RGB"),
              luma(smooth_rgb[..., 0].astype(int), smooth_rgb[..., 1].astype(int), smooth_rgb[..., 2].astype(int))))


def filter_types(data, height, row_bytes):
    import zlib
    pos, idat = 8, b""
    while pos < len(data):
        n = int.from_bytes(data[pos:pos + 4], "big")
        if data[pos + 4:pos + 8] == b"IDAT":
            idat += data[pos + 8:pos + 8 + n]
        pos += n + 12
    raw = zlib.decompress(idat)
    return sorted({raw[y * (row_bytes + 1)] for y in range(height)})


body = []
names = []
for name, img, gray in cases:
    data = img if isinstance(img, bytes) else png_bytes(img)
    gray = np.asarray(gray)
    body.append(c_bytes(f"{name}_png", data))
    body.append(c_gray(f"{name}_gray", gray))
    names.append((name, gray.shape[1], gray.shape[0]))
used = filter_types(png_bytes(Image.fromarray(smooth_rgb, "RGB")), 48, 64 * 3)
body.append(f"// filter types used by filtered_rgb's rows: {used}")
body.append("struct png_case { const char* name; const unsigned char* png; std::size_t png_size; "
            "const unsigned char* gray; int width, height; };")
body.append("inline constexpr png_case png_cases[] = {")
for name, cw, ch in names:
    body.append(f"    {{\"{name}\", {name}_png, sizeof {name}_png, {name}_gray, {cw}, {ch}}},")
body.append("};")

print(f"""#pragma once
// PNG files encoded by Pillow and the gray values mbk must decode them to.
// GENERATED by tests/reference/gen_png.py with Debian's /usr/bin/python3 (Pillow {Image.__version__}).
// Do not edit: rerun `/usr/bin/python3 tests/reference/gen_png.py` instead.

#include <cstddef>

namespace mbk_ref::png {{

{chr(10).join(body)}

}}  // namespace mbk_ref::png""")
