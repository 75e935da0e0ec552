#!/usr/bin/env python3
"""Writes the spec-edge seed files in fuzz/seeds/spec-edge/ (committed; rerun
after editing this script: `python3 fuzz/seeds/gen_spec_edge.py`).

Each file is a small glTF 2.0 document, valid or nearly valid, centred on one
part of the spec (a top-level property, an accessor form, an extension, an
animation path or interpolation), so that the fuzzer's mutations start deep
inside the importer instead of at the JSON parser. Buffers are base64 data:
URIs (or the GLB BIN chunk); images are tiny embedded PNG, JPEG and WebP.
Only the standard library is used.
"""
import base64
import json
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "spec-edge")

# 2x2 images made once with sharp (PNG, baseline JPEG, lossy WebP); the
# import_structured target embeds the same files.
IMAGES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "images")
PNG, JPEG, WEBP = (open(os.path.join(IMAGES, n), "rb").read() for n in ("tiny.png", "tiny.jpg", "tiny.webp"))

FMT = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def data_uri(data, mime="application/octet-stream"):
    return f"data:{mime};base64," + base64.b64encode(data).decode()


class Doc:
    """A document under construction with one binary buffer."""

    def __init__(self, **top):
        self.bin = bytearray()
        self.j = {"asset": {"version": "2.0", "generator": "kinema fuzz/seeds/gen_spec_edge.py"}}
        self.j.update(top)

    def add(self, key, obj):
        self.j.setdefault(key, []).append(obj)
        return len(self.j[key]) - 1

    def view(self, data, target=None, stride=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        if stride:
            v["byteStride"] = stride
        self.bin += data
        return self.add("bufferViews", v)

    def acc(self, values, typ="VEC3", ctype=5126, normalized=False, target=None, minmax=None, view=True):
        """An accessor over flat `values`; min/max computed for POSITION-like data."""
        width = WIDTH[typ]
        count = len(values) // width
        a = {"componentType": ctype, "count": count, "type": typ}
        if view:
            a["bufferView"] = self.view(struct.pack("<%d%s" % (len(values), FMT[ctype]), *values), target)
            a["byteOffset"] = 0
        if normalized:
            a["normalized"] = True
        if minmax:
            cols = [values[i::width] for i in range(width)]
            a["min"] = [min(c) for c in cols]
            a["max"] = [max(c) for c in cols]
        return self.add("accessors", a)

    def triangle(self, **prim_extra):
        pos = self.acc([0, 0, 0, 1, 0, 0, 0, 1, 0], minmax=True)
        prim = {"attributes": {"POSITION": pos}}
        prim.update(prim_extra)
        return self.add("meshes", {"primitives": [prim]})

    def quad_prim(self):
        """An indexed quad with normals and UVs: the attributes of a textured primitive."""
        pos = self.acc([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], minmax=True, target=ARRAY_BUFFER)
        nrm = self.acc([0, 0, 1] * 4, target=ARRAY_BUFFER)
        uv = self.acc([0, 1, 1, 1, 1, 0, 0, 0], "VEC2", target=ARRAY_BUFFER)
        idx = self.acc([0, 1, 2, 0, 2, 3], "SCALAR", 5123, target=ELEMENT_ARRAY_BUFFER)
        return {"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}, "indices": idx}

    def scene_of(self, nodes):
        self.j["scenes"] = [{"nodes": nodes}]
        self.j["scene"] = 0

    def finish(self, embed=True):
        if self.bin or "bufferViews" in self.j:
            while len(self.bin) % 4:
                self.bin.append(0)
            buf = {"byteLength": len(self.bin)}
            if embed:
                buf["uri"] = data_uri(bytes(self.bin))
            self.j["buffers"] = [buf] + self.j.get("buffers", [])[1:]
        return self.j


def glb(doc_json, bin_bytes=None):
    js = json.dumps(doc_json, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if bin_bytes is not None:
        b = bytes(bin_bytes) + b"\0" * (-len(bin_bytes) % 4)
        chunks += struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


FILES = {}


def seed(name):
    def register(fn):
        FILES[name] = fn
        return fn

    return register


def write_all():
    os.makedirs(OUT, exist_ok=True)
    for name, fn in FILES.items():
        out = fn()
        data = out if isinstance(out, (bytes, bytearray)) else json.dumps(out, indent=1).encode() + b"\n"
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    print(f"{len(FILES)} seeds in {OUT}")


# ---- asset, scene, scenes, nodes -------------------------------------------------------------


@seed("asset-minimal.gltf")
def _():
    return {"asset": {"version": "2.0"}}


@seed("asset-full.gltf")
def _():
    return {
        "asset": {"version": "2.0", "minVersion": "2.0", "generator": "g", "copyright": "c", "extras": {"a": 1}},
        "extras": {"top": [1, 2, 3]},
        "extensions": {"VENDOR_unknown": {"x": 1}},
        "extensionsUsed": ["VENDOR_unknown"],
    }


@seed("empty-arrays.gltf")
def _():
    d = {"asset": {"version": "2.0"}}
    for k in ["scenes", "nodes", "meshes", "accessors", "bufferViews", "buffers", "images", "textures", "samplers",
              "materials", "skins", "animations", "cameras", "extensionsUsed", "extensionsRequired"]:
        d[k] = []
    return d


@seed("scenes-multiple.gltf")
def _():
    d = Doc()
    m = d.triangle()
    a = d.add("nodes", {"mesh": m, "name": "a"})
    b = d.add("nodes", {"mesh": m, "translation": [2, 0, 0]})
    d.j["scenes"] = [{"nodes": [a], "name": "first"}, {"nodes": [a, b]}, {}]
    d.j["scene"] = 1
    return d.finish()


@seed("scene-no-default.gltf")
def _():
    d = Doc()
    m = d.triangle()
    d.j["scenes"] = [{"nodes": [d.add("nodes", {"mesh": m})]}]
    return d.finish()


@seed("nodes-trs-hierarchy.gltf")
def _():
    d = Doc()
    m = d.triangle()
    leaf = d.add("nodes", {"mesh": m, "scale": [2, 2, 2]})
    mid = d.add("nodes", {"children": [leaf], "rotation": [0, 0.7071068, 0, 0.7071068]})
    root = d.add("nodes", {"children": [mid], "translation": [1, 2, 3], "name": "root", "extras": {}})
    d.add("nodes", {"name": "orphan"})
    d.scene_of([root])
    return d.finish()


@seed("nodes-matrix.gltf")
def _():
    d = Doc()
    m = d.triangle()
    n = d.add("nodes", {"mesh": m, "matrix": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 5, 6, 7, 1]})
    d.add("nodes", {"mesh": m, "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1], "children": [n]})
    d.scene_of([1])
    return d.finish()


@seed("nodes-non-unit-quaternion.gltf")
def _():
    d = Doc()
    m = d.triangle()
    d.scene_of([d.add("nodes", {"mesh": m, "rotation": [0, 0, 2, 2], "scale": [0, 1, -1]})])
    return d.finish()


# ---- meshes and accessors --------------------------------------------------------------------


@seed("mesh-triangle-unindexed.gltf")
def _():
    d = Doc()
    d.scene_of([d.add("nodes", {"mesh": d.triangle()})])
    return d.finish()


for _ctype, _name in [(5121, "u8"), (5123, "u16"), (5125, "u32")]:

    def _indexed(ctype=_ctype):
        d = Doc()
        pos = d.acc([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], minmax=True, target=ARRAY_BUFFER)
        idx = d.acc([0, 1, 2, 0, 2, 3], "SCALAR", ctype, target=ELEMENT_ARRAY_BUFFER)
        m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": pos}, "indices": idx, "mode": 4}]})
        d.scene_of([d.add("nodes", {"mesh": m})])
        return d.finish()

    seed(f"mesh-indexed-{_name}.gltf")(_indexed)


@seed("mesh-all-attributes.gltf")
def _():
    d = Doc()
    p = d.quad_prim()
    p["attributes"]["TANGENT"] = d.acc([1, 0, 0, 1] * 4, "VEC4")
    p["attributes"]["TEXCOORD_1"] = d.acc([0, 0, 1, 0, 1, 1, 0, 1], "VEC2")
    p["attributes"]["COLOR_0"] = d.acc([1, 0, 0, 1] * 4, "VEC4")
    p["attributes"]["COLOR_1"] = d.acc([1, 1, 0] * 4, "VEC3")
    p["attributes"]["_CUSTOM"] = d.acc([1, 2, 3, 4], "SCALAR")
    m = d.add("meshes", {"primitives": [p], "name": "all"})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("mesh-normalized-ints.gltf")
def _():
    d = Doc()
    p = d.quad_prim()
    p["attributes"]["TEXCOORD_0"] = d.acc([0, 255, 255, 255, 255, 0, 0, 0], "VEC2", 5121, normalized=True)
    p["attributes"]["TEXCOORD_1"] = d.acc([0, 65535, 65535, 65535, 65535, 0, 0, 0], "VEC2", 5123, normalized=True)
    p["attributes"]["COLOR_0"] = d.acc([255, 0, 0, 255] * 4, "VEC4", 5121, normalized=True)
    p["attributes"]["COLOR_1"] = d.acc([65535, 0, 0] * 4, "VEC3", 5123, normalized=True)
    m = d.add("meshes", {"primitives": [p]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("mesh-modes.gltf")
def _():
    d = Doc()
    pos = d.acc([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], minmax=True)
    prims = [{"attributes": {"POSITION": pos}, "mode": m} for m in range(7)]
    m = d.add("meshes", {"primitives": prims})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("mesh-morph-targets.gltf")
def _():
    d = Doc()
    p = d.quad_prim()
    t0 = {"POSITION": d.acc([0, 0, 1] * 4, minmax=True), "NORMAL": d.acc([0, 0, 0] * 4)}
    t1 = {"POSITION": d.acc([1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0], minmax=True), "TANGENT": d.acc([0, 0, 0] * 4)}
    p["targets"] = [t0, t1]
    m = d.add("meshes", {"primitives": [p], "weights": [0.5, 0.25], "extras": {"targetNames": ["up", "right"]}})
    d.scene_of([d.add("nodes", {"mesh": m, "weights": [1, 0]})])
    return d.finish()


@seed("accessor-sparse.gltf")
def _():
    d = Doc()
    base = d.acc([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], minmax=True)
    acc = d.j["accessors"][base]
    acc["sparse"] = {
        "count": 2,
        "indices": {"bufferView": d.view(struct.pack("<2H", 1, 3)), "componentType": 5123},
        "values": {"bufferView": d.view(struct.pack("<6f", 2, 0, 0, 2, 2, 0)), "byteOffset": 0},
    }
    acc["max"] = [2, 2, 0]
    m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": base}, "mode": 5}]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("accessor-sparse-no-bufferview.gltf")
def _():
    d = Doc()
    acc = {"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0], "sparse": {
        "count": 2,
        "indices": {"bufferView": d.view(struct.pack("<2B", 1, 2)), "componentType": 5121},
        "values": {"bufferView": d.view(struct.pack("<6f", 1, 0, 0, 0, 1, 0))},
    }}
    a = d.add("accessors", acc)
    m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": a}}]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("accessor-no-bufferview.gltf")
def _():
    d = Doc()
    a = d.add("accessors", {"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]})
    n = d.add("accessors", {"componentType": 5126, "count": 3, "type": "VEC3"})
    m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": a, "NORMAL": n}}]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish(embed=True)


@seed("accessor-sparse-morph-target.gltf")
def _():
    d = Doc()
    p = d.quad_prim()
    t = d.add("accessors", {"componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 1],
                            "sparse": {"count": 1,
                                       "indices": {"bufferView": d.view(struct.pack("<I", 2)), "componentType": 5125},
                                       "values": {"bufferView": d.view(struct.pack("<3f", 0, 0, 1))}}})
    p["targets"] = [{"POSITION": t}]
    m = d.add("meshes", {"primitives": [p], "weights": [1]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("bufferview-interleaved-stride.gltf")
def _():
    d = Doc()
    verts = [(0, 0, 0, 0, 0, 1), (1, 0, 0, 0, 0, 1), (0, 1, 0, 0, 0, 1)]
    data = b"".join(struct.pack("<6f", *v) + b"\0" * 8 for v in verts)  # 32-byte stride with padding
    v = d.view(data, ARRAY_BUFFER, stride=32)
    pos = d.add("accessors", {"bufferView": v, "componentType": 5126, "count": 3, "type": "VEC3",
                              "min": [0, 0, 0], "max": [1, 1, 0]})
    nrm = d.add("accessors", {"bufferView": v, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"})
    m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm}}]})
    d.scene_of([d.add("nodes", {"mesh": m})])
    return d.finish()


@seed("accessor-matrix-types.gltf")
def _():
    d = Doc()
    d.acc([1, 0, 0, 1], "MAT2")
    d.acc([1, 0, 0, 0, 1, 0, 0, 0, 1], "MAT3")
    d.acc([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "MAT4")
    d.acc([1, 2, 3, 4], "VEC4", 5122, normalized=True)
    d.acc([-128, 127], "VEC2", 5120, normalized=True)
    d.scene_of([d.add("nodes", {"mesh": d.triangle()})])
    return d.finish()


# ---- buffers ---------------------------------------------------------------------------------


@seed("buffers-multiple-mime.gltf")
def _():
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    return {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": 36, "uri": data_uri(pos)},
                    {"byteLength": 8, "uri": data_uri(idx, "application/gltf-buffer"), "name": "indices"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 1, "byteLength": 6, "byteOffset": 0}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0],
                       "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0,
    }


@seed("buffer-no-uri.gltf")
def _():
    d = Doc()
    d.scene_of([d.add("nodes", {"mesh": d.triangle()})])
    return d.finish(embed=False)


@seed("buffer-no-uri.glb")
def _():
    d = Doc()
    d.scene_of([d.add("nodes", {"mesh": d.triangle()})])
    return glb(d.finish(embed=False), d.bin)


@seed("glb-json-only.glb")
def _():
    return glb({"asset": {"version": "2.0"}, "scenes": [{}], "scene": 0})


@seed("glb-bin-and-data-uri.glb")
def _():
    d = Doc()
    d.scene_of([d.add("nodes", {"mesh": d.triangle()})])
    j = d.finish(embed=False)
    j["buffers"].append({"byteLength": 4, "uri": data_uri(b"\0\0\x80\x3f")})
    return glb(j, d.bin)


@seed("utf8-bom.gltf")
def _():
    d = Doc()
    d.scene_of([d.add("nodes", {"mesh": d.triangle(), "name": "h\u00e9llo \u2603"})])
    return b"\xef\xbb\xbf" + json.dumps(d.finish(), ensure_ascii=False).encode()


# ---- images, textures, samplers, materials ---------------------------------------------------


def textured(d, material):
    """A textured quad using `material`."""
    p = d.quad_prim()
    p["material"] = d.add("materials", material)
    m = d.add("meshes", {"primitives": [p]})
    d.scene_of([d.add("nodes", {"mesh": m})])


@seed("images-uri-png.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": data_uri(PNG, "image/png"), "name": "png"})
    tex = d.add("textures", {"source": img})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}})
    return d.finish()


@seed("images-uri-jpeg-no-mime-prefix.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": "data:;base64," + base64.b64encode(JPEG).decode()})
    tex = d.add("textures", {"source": img})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}})
    return d.finish()


@seed("images-bufferview.glb")
def _():
    d = Doc()
    png = d.add("images", {"bufferView": d.view(PNG), "mimeType": "image/png"})
    jpg = d.add("images", {"bufferView": d.view(JPEG), "mimeType": "image/jpeg"})
    t0 = d.add("textures", {"source": png})
    t1 = d.add("textures", {"source": jpg})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": t0},
                                          "metallicRoughnessTexture": {"index": t1}}})
    return glb(d.finish(embed=False), d.bin)


@seed("images-bufferview.gltf")
def _():
    d = Doc()
    img = d.add("images", {"bufferView": d.view(JPEG), "mimeType": "image/jpeg"})
    textured(d, {"emissiveTexture": {"index": d.add("textures", {"source": img})}, "emissiveFactor": [1, 1, 1]})
    return d.finish()


@seed("images-neither-uri-nor-view.gltf")
def _():
    d = Doc()
    img = d.add("images", {"name": "nothing"})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": d.add("textures", {"source": img})}}})
    return d.finish()


@seed("images-bufferview-no-mime.gltf")
def _():
    d = Doc()
    img = d.add("images", {"bufferView": d.view(PNG)})
    textured(d, {"normalTexture": {"index": d.add("textures", {"source": img}), "scale": 0.5}})
    return d.finish()


@seed("issue19-crash.gltf")
def _():
    return {"asset": {"version": "2.0"}, "textures": [{"source": 0}], "images": [{"mimeType": "image/png"}]}


@seed("textures-no-source.gltf")
def _():
    d = Doc()
    tex = d.add("textures", {"sampler": d.add("samplers", {})})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}})
    return d.finish()


@seed("samplers-all-modes.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": data_uri(PNG, "image/png")})
    filters = [(9728, 9984), (9729, 9985), (9728, 9986), (9729, 9987), (None, 9728), (9729, None)]
    wraps = [33071, 33648, 10497]
    for i, (mag, mn) in enumerate(filters):
        s = {"wrapS": wraps[i % 3], "wrapT": wraps[(i + 1) % 3]}
        if mag:
            s["magFilter"] = mag
        if mn:
            s["minFilter"] = mn
        d.add("samplers", s)
        d.add("textures", {"source": img, "sampler": i})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": 3}},
                 "occlusionTexture": {"index": 4, "strength": 0.5}})
    return d.finish()


@seed("materials-all-textures.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": data_uri(PNG, "image/png")})
    t = [d.add("textures", {"source": img}) for _ in range(5)]
    p = d.quad_prim()
    p["attributes"]["TEXCOORD_1"] = d.acc([0, 0, 1, 0, 1, 1, 0, 1], "VEC2")
    p["material"] = d.add("materials", {
        "name": "everything",
        "pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.25, 0.75], "baseColorTexture": {"index": t[0]},
                                 "metallicFactor": 0.5, "roughnessFactor": 0.25,
                                 "metallicRoughnessTexture": {"index": t[1], "texCoord": 1}},
        "normalTexture": {"index": t[2], "scale": 2, "texCoord": 1},
        "occlusionTexture": {"index": t[3], "strength": 0.5},
        "emissiveTexture": {"index": t[4]}, "emissiveFactor": [1, 0.5, 0],
        "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True, "extras": {"k": "v"},
    })
    d.scene_of([d.add("nodes", {"mesh": d.add("meshes", {"primitives": [p]})})])
    return d.finish()


@seed("materials-alpha-modes.gltf")
def _():
    d = Doc()
    prims = []
    for mode in ["OPAQUE", "MASK", "BLEND"]:
        p = d.quad_prim()
        p["material"] = d.add("materials", {"alphaMode": mode, "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.5]}})
        prims.append(p)
    prims.append(d.quad_prim())  # default material
    d.scene_of([d.add("nodes", {"mesh": d.add("meshes", {"primitives": prims})})])
    return d.finish()


@seed("materials-khr-extensions.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": data_uri(PNG, "image/png")})
    t = d.add("textures", {"source": img})
    exts = ["KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume", "KHR_materials_emissive_strength"]
    textured(d, {
        "emissiveFactor": [1, 1, 1],
        "extensions": {
            "KHR_materials_transmission": {"transmissionFactor": 0.9, "transmissionTexture": {"index": t}},
            "KHR_materials_ior": {"ior": 1.33},
            "KHR_materials_volume": {"thicknessFactor": 0.5, "thicknessTexture": {"index": t, "texCoord": 0},
                                     "attenuationDistance": 2.0, "attenuationColor": [1, 0.5, 0.5]},
            "KHR_materials_emissive_strength": {"emissiveStrength": 5.0},
        }})
    d.j["extensionsUsed"] = exts
    d.j["extensionsRequired"] = exts[:2]
    return d.finish()


@seed("material-texture-transform.gltf")
def _():
    d = Doc()
    img = d.add("images", {"uri": data_uri(PNG, "image/png")})
    t = d.add("textures", {"source": img})
    tt = {"KHR_texture_transform": {"offset": [0.5, 0], "rotation": 1.5707963, "scale": [2, 2], "texCoord": 0}}
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": t, "extensions": tt}},
                 "normalTexture": {"index": t, "extensions": {"KHR_texture_transform": {"scale": [-1, 1]}}}})
    d.j["extensionsUsed"] = ["KHR_texture_transform"]
    d.j["extensionsRequired"] = ["KHR_texture_transform"]
    return d.finish()


@seed("ext-texture-webp.gltf")
def _():
    d = Doc()
    png = d.add("images", {"uri": data_uri(PNG, "image/png")})
    webp = d.add("images", {"uri": data_uri(WEBP, "image/webp")})
    t = d.add("textures", {"source": png, "extensions": {"EXT_texture_webp": {"source": webp}}})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}})
    d.j["extensionsUsed"] = ["EXT_texture_webp"]
    return d.finish()


@seed("ext-texture-webp-only.gltf")
def _():
    d = Doc()
    webp = d.add("images", {"bufferView": d.view(WEBP), "mimeType": "image/webp"})
    t = d.add("textures", {"extensions": {"EXT_texture_webp": {"source": webp}}})
    textured(d, {"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}})
    d.j["extensionsUsed"] = ["EXT_texture_webp"]
    d.j["extensionsRequired"] = ["EXT_texture_webp"]
    return d.finish()


# ---- skins -----------------------------------------------------------------------------------


def skinned(d, ibm=True, joints_ctype=5123, weights_ctype=5126, eight=False, skeleton=False):
    p = d.quad_prim()
    jn = [0, 1, 0, 0] * 4
    if weights_ctype == 5126:
        wt = [0.75, 0.25, 0, 0] * 4
    else:
        full = 255 if weights_ctype == 5121 else 65535
        wt = [full - full // 4, full // 4, 0, 0] * 4
    p["attributes"]["JOINTS_0"] = d.acc(jn, "VEC4", joints_ctype)
    p["attributes"]["WEIGHTS_0"] = d.acc(wt, "VEC4", weights_ctype, normalized=weights_ctype != 5126)
    if eight:
        p["attributes"]["JOINTS_1"] = d.acc([1, 0, 0, 0] * 4, "VEC4", joints_ctype)
        p["attributes"]["WEIGHTS_1"] = d.acc([0.0] * 16, "VEC4")
    m = d.add("meshes", {"primitives": [p]})
    j1 = d.add("nodes", {"translation": [0, 1, 0], "name": "j1"})
    j0 = d.add("nodes", {"children": [j1], "name": "j0"})
    skin = {"joints": [j0, j1], "name": "skin"}
    if ibm:
        eye = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]
        skin["inverseBindMatrices"] = d.acc(eye + [0, 0, 0, 1] + eye + [0, -1, 0, 1], "MAT4")
    if skeleton:
        skin["skeleton"] = j0
    s = d.add("skins", skin)
    body = d.add("nodes", {"mesh": m, "skin": s})
    d.scene_of([j0, body])
    return j0, j1


@seed("skin-inverse-bind-matrices.gltf")
def _():
    d = Doc()
    skinned(d)
    return d.finish()


@seed("skin-no-inverse-bind-matrices.gltf")
def _():
    d = Doc()
    skinned(d, ibm=False, joints_ctype=5121, weights_ctype=5121)
    return d.finish()


@seed("skin-eight-influences-skeleton.gltf")
def _():
    d = Doc()
    skinned(d, eight=True, skeleton=True, weights_ctype=5123)
    return d.finish()


@seed("skin-animated.glb")
def _():
    d = Doc()
    j0, j1 = skinned(d)
    t = d.acc([0, 0.5, 1], "SCALAR", minmax=True)
    r = d.acc([0, 0, 0, 1, 0, 0, 0.3826834, 0.9238795, 0, 0, 0.7071068, 0.7071068], "VEC4")
    d.add("animations", {"samplers": [{"input": t, "output": r}], "channels": [
        {"sampler": 0, "target": {"node": j1, "path": "rotation"}}]})
    return glb(d.finish(embed=False), d.bin)


# ---- animations ------------------------------------------------------------------------------


def animated(path, interpolation, values, typ, ctype=5126, normalized=False, morph=False, keys=3):
    d = Doc()
    if morph:
        p = d.quad_prim()
        p["targets"] = [{"POSITION": d.acc([0, 0, 1] * 4, minmax=True)}, {"POSITION": d.acc([1, 0, 0] * 4, minmax=True)}]
        m = d.add("meshes", {"primitives": [p], "weights": [0, 0]})
    else:
        m = d.triangle()
    n = d.add("nodes", {"mesh": m})
    d.scene_of([n])
    times = [i * 0.5 for i in range(keys)]
    t = d.acc(times, "SCALAR", minmax=True)
    o = d.acc(values, typ, ctype, normalized=normalized)
    s = {"input": t, "output": o}
    if interpolation:
        s["interpolation"] = interpolation
    d.add("animations", {"name": f"{path}-{interpolation}", "samplers": [s],
                         "channels": [{"sampler": 0, "target": {"node": n, "path": path}}]})
    return d.finish()


seed("anim-translation-linear.gltf")(lambda: animated("translation", "LINEAR", [0, 0, 0, 1, 0, 0, 1, 1, 0], "VEC3"))
seed("anim-translation-default-interp.gltf")(lambda: animated("translation", None, [0, 0, 0, 1, 0, 0, 1, 1, 0], "VEC3"))
seed("anim-rotation-step.gltf")(
    lambda: animated("rotation", "STEP", [0, 0, 0, 1, 0, 0.7071068, 0, 0.7071068, 0, 1, 0, 0], "VEC4"))
seed("anim-rotation-normalized-i16.gltf")(
    lambda: animated("rotation", "LINEAR", [0, 0, 0, 32767, 0, 23170, 0, 23170, 0, 32767, 0, 0], "VEC4", 5122, True))
seed("anim-scale-cubicspline.gltf")(
    lambda: animated("scale", "CUBICSPLINE", [0, 0, 0, 1, 1, 1, 0, 0, 0] + [0, 0, 0, 2, 2, 2, 0, 0, 0]
                     + [0, 0, 0, 1, 1, 1, 0, 0, 0], "VEC3"))
seed("anim-rotation-cubicspline.gltf")(
    lambda: animated("rotation", "CUBICSPLINE", [0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0]
                     + [0, 0, 0, 0, 0, 0.7071068, 0, 0.7071068, 0, 0, 0, 0], "VEC4", keys=2))
seed("anim-weights-linear.gltf")(lambda: animated("weights", "LINEAR", [0, 0, 1, 0, 0, 1], "SCALAR", morph=True))
seed("anim-weights-cubicspline-u8.gltf")(
    lambda: animated("weights", "CUBICSPLINE", [0, 0, 0, 0, 255, 0] + [0, 0, 255, 255, 0, 0], "SCALAR", 5121, True,
                     morph=True, keys=2))


@seed("anim-multi-channel.gltf")
def _():
    d = Doc()
    m = d.triangle()
    a = d.add("nodes", {"mesh": m})
    b = d.add("nodes", {"mesh": m, "children": [a]})
    d.scene_of([b])
    t = d.acc([0, 1, 2, 3], "SCALAR", minmax=True)
    t2 = d.acc([0.5, 4], "SCALAR", minmax=True)
    tr = d.acc([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], "VEC3")
    sc = d.acc([1, 1, 1, 2, 2, 2], "VEC3")
    d.add("animations", {"name": "one", "samplers": [{"input": t, "output": tr}, {"input": t2, "output": sc, "interpolation": "STEP"}],
                         "channels": [{"sampler": 0, "target": {"node": a, "path": "translation"}},
                                      {"sampler": 1, "target": {"node": b, "path": "scale"}},
                                      {"sampler": 1, "target": {"node": a, "path": "scale"}}]})
    d.add("animations", {"name": "two", "samplers": [{"input": t2, "output": sc}],
                         "channels": [{"sampler": 0, "target": {"node": b, "path": "scale"}}]})
    return d.finish()


@seed("anim-channel-without-node.gltf")
def _():
    j = animated("translation", "LINEAR", [0, 0, 0, 1, 0, 0, 1, 1, 0], "VEC3")
    del j["animations"][0]["channels"][0]["target"]["node"]
    return j


@seed("khr-animation-pointer.gltf")
def _():
    j = animated("translation", "LINEAR", [0, 0, 0, 1, 0, 0, 1, 1, 0], "VEC3")
    target = j["animations"][0]["channels"][0]["target"]
    target["path"] = "pointer"
    del target["node"]
    target["extensions"] = {"KHR_animation_pointer": {"pointer": "/nodes/0/translation"}}
    j["extensionsUsed"] = ["KHR_animation_pointer"]
    return j


# ---- cameras, lights, instancing, quantization -----------------------------------------------


@seed("cameras.gltf")
def _():
    d = Doc()
    m = d.triangle()
    c0 = d.add("cameras", {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.01, "zfar": 100, "aspectRatio": 1.5}, "name": "p"})
    c1 = d.add("cameras", {"type": "perspective", "perspective": {"yfov": 1.2, "znear": 0.1}})
    c2 = d.add("cameras", {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 1, "znear": 0, "zfar": 10}})
    nodes = [d.add("nodes", {"mesh": m})] + [d.add("nodes", {"camera": c, "translation": [0, 0, 5 + c]}) for c in (c0, c1, c2)]
    d.scene_of(nodes)
    return d.finish()


@seed("lights-punctual.gltf")
def _():
    d = Doc()
    m = d.triangle()
    lights = [{"type": "point", "color": [1, 0.5, 0.25], "intensity": 10, "range": 5, "name": "pt"},
              {"type": "spot", "intensity": 3, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
              {"type": "spot", "spot": {}},
              {"type": "directional", "intensity": 2}]
    d.j["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
    d.j["extensionsUsed"] = ["KHR_lights_punctual"]
    nodes = [d.add("nodes", {"mesh": m})]
    for i in range(len(lights)):
        nodes.append(d.add("nodes", {"translation": [i, 2, 0], "rotation": [-0.7071068, 0, 0, 0.7071068],
                                     "extensions": {"KHR_lights_punctual": {"light": i}}}))
    d.scene_of(nodes)
    return d.finish()


@seed("ext-mesh-gpu-instancing.gltf")
def _():
    d = Doc()
    m = d.triangle()
    attrs = {"TRANSLATION": d.acc([0, 0, 0, 2, 0, 0, 4, 0, 0], "VEC3"),
             "ROTATION": d.acc([0, 0, 0, 1] * 3, "VEC4"),
             "SCALE": d.acc([1, 1, 1] * 3, "VEC3")}
    d.scene_of([d.add("nodes", {"mesh": m, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": attrs}}})])
    d.j["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    return d.finish()


@seed("ext-mesh-gpu-instancing-required.gltf")
def _():
    j = FILES["ext-mesh-gpu-instancing.gltf"]()
    j["extensionsRequired"] = ["EXT_mesh_gpu_instancing"]
    return j


@seed("khr-mesh-quantization.gltf")
def _():
    d = Doc()
    pos = d.acc([0, 0, 0, 32767, 0, 0, 0, 32767, 0], "VEC3", 5122, normalized=True, minmax=True)
    nrm = d.acc([0, 0, 127, 0, 0, 0, 127, 0, 0, 127, 0, 0], "VEC4", 5120, normalized=True)  # padded VEC3 in VEC4 slot
    d.j["accessors"][nrm]["type"] = "VEC3"
    d.j["accessors"][nrm]["count"] = 3
    uv = d.acc([0, 0, 65535, 0, 0, 65535], "VEC2", 5123, normalized=True)
    m = d.add("meshes", {"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}}]})
    d.scene_of([d.add("nodes", {"mesh": m, "scale": [1 / 32767] * 3})])
    d.j["extensionsUsed"] = ["KHR_mesh_quantization"]
    d.j["extensionsRequired"] = ["KHR_mesh_quantization"]
    return d.finish()


@seed("khr-mesh-quantization-unrequired.gltf")
def _():
    j = FILES["khr-mesh-quantization.gltf"]()
    del j["extensionsRequired"]
    return j


# ---- extras, extensions lists, kinema's own extras -------------------------------------------


@seed("extras-everywhere.gltf")
def _():
    j = FILES["materials-all-textures.gltf"]()
    for key, value in list(j.items()):
        if isinstance(value, list):
            for obj in value:
                if isinstance(obj, dict):
                    obj["extras"] = {"from": key, "n": [1, {"deep": None}]}
    j["extras"] = "a string"
    return j


@seed("extensions-required-unsupported.gltf")
def _():
    j = FILES["mesh-triangle-unindexed.gltf"]()
    j["extensionsUsed"] = ["KHR_draco_mesh_compression", "EXT_meshopt_compression"]
    j["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    return j


@seed("extensions-used-not-required.gltf")
def _():
    j = FILES["mesh-triangle-unindexed.gltf"]()
    j["extensionsUsed"] = ["KHR_draco_mesh_compression", "KHR_materials_unlit", "VENDOR_x"]
    j["meshes"][0]["primitives"][0]["extensions"] = {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}
    j["materials"] = [{"extensions": {"KHR_materials_unlit": {}}}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    return j


@seed("kinema-analytic-extras.gltf")
def _():
    d = Doc()
    d.add("materials", {"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}})
    n = d.add("nodes", {"mesh": d.triangle(material=0)})
    d.j["scenes"] = [{"nodes": [n], "extras": {"kinema": {
        "spheres": [{"center": [0, 1, 0], "radius": 1, "material": 0}, {"center": [0, 0, 0], "radius": -1},
                    {"center": [1, 2, 3], "radius": 0.5, "material": 7}],
        "planes": [{"normal": [0, 2, 0], "offset": 0, "material": 0}, {"normal": [0, 0, 0], "offset": 1}]}}}]
    d.j["scene"] = 0
    return d.finish()


# ---- everything at once ----------------------------------------------------------------------


@seed("full-featured.gltf")
def _():
    d = Doc()
    j0, j1 = skinned(d)
    img = d.add("images", {"uri": data_uri(PNG, "image/png")})
    t = d.add("textures", {"source": img, "sampler": d.add("samplers", {"magFilter": 9729, "minFilter": 9987})})
    prim = d.j["meshes"][0]["primitives"][0]
    prim["material"] = d.add("materials", {"pbrMetallicRoughness": {"baseColorTexture": {"index": t}},
                                           "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}},
                                           "emissiveFactor": [0.1, 0.1, 0.1]})
    prim["targets"] = [{"POSITION": d.acc([0, 0, 0.5] * 4, minmax=True)}]
    d.j["meshes"][0]["weights"] = [0]
    times = d.acc([0, 1, 2], "SCALAR", minmax=True)
    rot = d.acc([0, 0, 0, 1, 0, 0, 0.3826834, 0.9238795, 0, 0, 0, 1], "VEC4")
    wts = d.acc([0, 1, 0], "SCALAR")
    body = len(d.j["nodes"]) - 1
    d.add("animations", {"name": "all", "samplers": [{"input": times, "output": rot}, {"input": times, "output": wts, "interpolation": "STEP"}],
                         "channels": [{"sampler": 0, "target": {"node": j1, "path": "rotation"}},
                                      {"sampler": 1, "target": {"node": body, "path": "weights"}}]})
    cam = d.add("cameras", {"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}})
    d.j["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "directional"}]}}
    d.j["extensionsUsed"] = ["KHR_lights_punctual", "KHR_materials_emissive_strength"]
    c = d.add("nodes", {"camera": cam, "translation": [0, 0, 4]})
    lnode = d.add("nodes", {"extensions": {"KHR_lights_punctual": {"light": 0}}})
    d.j["scenes"][0]["nodes"] += [c, lnode]
    return d.finish()


@seed("full-featured.glb")
def _():
    j = FILES["full-featured.gltf"]()
    uri = j["buffers"][0].pop("uri")
    return glb(j, base64.b64decode(uri.split(",", 1)[1]))


if __name__ == "__main__":
    write_all()
