"""A small .glb reader written for the tests (no glTF library): the JSON chunk, buffer views and
accessors, and PNG images decoded with zlib, so a test reads what an engine would read, independent
of Blender's importer.

Conventions kept as the glTF 2.0 specification states them: texture coordinates have (0, 0) at the
image's top-left (the first row of the PNG); Y is up; accessor component types 5126 float, 5123
unsigned short, 5125 unsigned int, 5121 unsigned byte.
"""

import json
import struct
import zlib

import numpy as np

_COMPONENT = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


class Glb:
    """``Glb(path)``: ``.json`` (the document), ``.bin`` (the binary chunk), and readers."""

    def __init__(self, path):
        data = open(path, "rb").read()
        magic, version, length = struct.unpack_from("<4sII", data, 0)
        assert magic == b"glTF" and version == 2 and length == len(data), "not a glTF 2.0 binary"
        pos, self.json, self.bin = 12, None, b""
        while pos < length:
            n, kind = struct.unpack_from("<I4s", data, pos)
            chunk = data[pos + 8 : pos + 8 + n]
            if kind == b"JSON":
                self.json = json.loads(chunk.decode("utf-8"))
            elif kind == b"BIN\x00":
                self.bin = chunk
            pos += 8 + n

    def view(self, index) -> bytes:
        bv = self.json["bufferViews"][index]
        start = bv.get("byteOffset", 0)
        return self.bin[start : start + bv["byteLength"]]

    def accessor(self, index) -> np.ndarray:
        acc = self.json["accessors"][index]
        dt = np.dtype(_COMPONENT[acc["componentType"]])
        w = _WIDTH[acc["type"]]
        bv = self.json["bufferViews"][acc["bufferView"]]
        stride = bv.get("byteStride", dt.itemsize * w)
        raw = self.view(acc["bufferView"])[acc.get("byteOffset", 0) :]
        rows = [
            np.frombuffer(raw[i * stride : i * stride + dt.itemsize * w], dt, w) for i in range(acc["count"])
        ]
        return np.array(rows).reshape(acc["count"], w) if w > 1 else np.array(rows).ravel()

    def image(self, index):
        """(mime type, (H, W, 4) float RGBA 0..1 as stored) of image ``index``."""
        img = self.json["images"][index]
        data = self.view(img["bufferView"])
        return img.get("mimeType", ""), decode_png(data)


def decode_png(data: bytes) -> np.ndarray:
    """(H, W, 4) float 0..1: an 8-bit RGB, RGBA, grey or grey+alpha PNG, stored values (no gamma)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, head = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack_from(">I4s", data, pos)
        body = data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = head
    assert depth == 8 and interlace == 0, f"only 8-bit non-interlaced PNGs (got depth {depth})"
    ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + w * ch)
    out = np.zeros((h, w * ch), np.int32)
    prev = np.zeros(w * ch, np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        cur = np.zeros(w * ch, np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:  # sub, average, Paeth: each byte depends on the one to its left
            for x in range(w * ch):
                a = cur[x - ch] if x >= ch else 0
                b, c = prev[x], (prev[x - ch] if x >= ch else 0)
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) & 255
        out[y] = cur
        prev = cur
    px = out.reshape(h, w, ch).astype(np.float64) / 255.0
    if ch == 1:
        px = np.concatenate([px.repeat(3, 2), np.ones((h, w, 1))], 2)
    elif ch == 2:
        px = np.concatenate([px[..., :1].repeat(3, 2), px[..., 1:]], 2)
    elif ch == 3:
        px = np.concatenate([px, np.ones((h, w, 1))], 2)
    return px


def sample(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear samples (N, 4) of ``image`` (H, W, 4; row 0 the top) at glTF texture coordinates
    ``uv`` (N, 2; (0, 0) the top-left corner of the image), texel centres at (i + 0.5) / size."""
    h, w = image.shape[:2]
    x = np.clip(uv[:, 0] * w - 0.5, 0, w - 1)
    y = np.clip(uv[:, 1] * h - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    top = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    bottom = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return top * (1 - fy) + bottom * fy
