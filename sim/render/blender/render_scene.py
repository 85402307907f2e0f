# The fixed Blender script of janus's Blender backend (sim/render/blender/blender_renderer.cc).
#
#   blender -b --factory-startup --python-exit-code 1 --python render_scene.py -- JOB.json
#
# JOB.json (written by janus): the scene.json path, the condition (Appearance fields), the
# movable groups present, renderer options and the frames (camera intrinsics K, size,
# world_from_camera, output EXR paths). The script builds the scene once and renders every
# frame twice into multilayer OpenEXR files:
#   rgb EXR:  Combined with `samples` samples and the normal pixel filter (linear light);
#   data EXR: Depth (planar z) and IndexOB (object pass index = class id + 1) from one
#             sample through the pixel centre (filter width 0.01), so no value is blended.
# After each frame it prints "JANUS_FRAME_DONE <index>" on stdout.
#
# Geometry follows sim/render/vtk/scene_mesh.cc exactly (same vertices and triangles for
# every primitive, the segment rule, omitted ground faces, window panes 5 cm proud of the
# facade, the seeded lit-window, bare-tree and sparse-foliage draws through a copy of
# core/rng.h), so depth and labels agree with VTK. VTK's level of detail (small objects
# not drawn beyond 120 m) is not reproduced: Blender draws everything.
#
# Nothing in the job or scene is executed: every string is used as data (names, paths).
import json
import math
import sys

import bpy

MASK = (1 << 64) - 1


# ---------------------------------------------------------------------------------------
# core/rng.h: FNV-1a, splitmix64 and xoshiro256**.
def _splitmix(x):
    x = (x + 0x9E3779B97F4A7C15) & MASK
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return x, z ^ (z >> 31)


def hash_string(s, h=1469598103934665603):
    for c in s.encode("utf-8"):
        h ^= c
        h = (h * 1099511628211) & MASK
    return h


def derive_seed(seed, stream):
    _, z = _splitmix((seed ^ hash_string(stream)) & MASK)
    return z


def _rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & MASK


class Rng:
    def __init__(self, seed):
        x = seed & MASK
        self.s = []
        for _ in range(4):
            x, z = _splitmix(x)
            self.s.append(z)

    def next(self):
        s = self.s
        result = (_rotl((s[1] * 5) & MASK, 7) * 9) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
        return result

    def uniform(self):
        return (self.next() >> 11) * (1.0 / 9007199254740992.0)


# ---------------------------------------------------------------------------------------
# Small vector helpers (no numpy in Debian's Blender Python).
def quat_to_matrix(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def mat_vec(r, v):
    return (r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2])


def param(o, key, default):
    return float(o["params"].get(key, default))


# ---------------------------------------------------------------------------------------
# Tessellation: a line-by-line port of scene_mesh.cc (Emitter, EmitBox, ...).
class Mesh:
    def __init__(self):
        self.points = []     # (x, y, z) world
        self.colors = []     # (r, g, b) linear albedo per vertex
        self.triangles = []  # (a, b, c)


class Emitter:
    def __init__(self, o, color, mesh):
        self.rot = quat_to_matrix(o["world_from_object"]["q"])
        self.t = o["world_from_object"]["t"]
        self.color = tuple(color)
        self.mesh = mesh

    def world(self, p):
        q = mat_vec(self.rot, p)
        return (q[0] + self.t[0], q[1] + self.t[1], q[2] + self.t[2])

    def vertex(self, p):
        self.mesh.points.append(self.world(p))
        self.mesh.colors.append(self.color)
        return len(self.mesh.points) - 1

    def triangle(self, a, b, c):
        self.mesh.triangles.append((a, b, c))

    def quad(self, a, b, c, d):
        self.triangle(a, b, c)
        self.triangle(a, c, d)


def rests_on_ground(e, base_z):
    if e.rot[2][2] <= 0.999:
        return False
    return e.world((0.0, 0.0, base_z))[2] <= 0.2


def emit_box(e, size):
    h = [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]]
    grounded = rests_on_ground(e, -h[2])
    for axis in range(3):
        for sign in (-1, 1):
            if axis == 2 and sign < 0 and grounded:
                continue
            ta = 1 if axis == 0 else 0
            tb = 1 if axis == 2 else 2
            n = [0.0, 0.0, 0.0]
            n[axis] = float(sign)
            ua = [0.0, 0.0, 0.0]
            ub = [0.0, 0.0, 0.0]
            ua[ta] = 1.0
            ub[tb] = 1.0
            cr = (ua[1] * ub[2] - ua[2] * ub[1], ua[2] * ub[0] - ua[0] * ub[2],
                  ua[0] * ub[1] - ua[1] * ub[0])
            if cr[0] * n[0] + cr[1] * n[1] + cr[2] * n[2] < 0:
                ua = [-ua[0], -ua[1], -ua[2]]
            idx = []
            for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = tuple(n[i] * h[i] + sa * h[ta] * ua[i] + sb * h[tb] * ub[i] for i in range(3))
                idx.append(e.vertex(p))
            e.quad(*idx)


def emit_cylinder_or_cone(e, size, segments, cone):
    r, height = size[0], size[2]
    bottom, top = [], []
    for i in range(segments + 1):
        a = 2 * math.pi * i / segments
        c, s = math.cos(a), math.sin(a)
        bottom.append(e.vertex((r * c, r * s, 0.0)))
        top.append(e.vertex((0.0, 0.0, height)) if cone else e.vertex((r * c, r * s, height)))
    for i in range(segments):
        if cone:
            e.triangle(bottom[i], bottom[i + 1], top[i])
        else:
            e.quad(bottom[i], bottom[i + 1], top[i + 1], top[i])
    grounded = rests_on_ground(e, 0.0)
    for cap in range(1 if grounded else 0, 1 if cone else 2):
        z = 0.0 if cap == 0 else height
        centre = e.vertex((0.0, 0.0, z))
        ring = []
        for i in range(segments):
            a = 2 * math.pi * i / segments
            ring.append(e.vertex((r * math.cos(a), r * math.sin(a), z)))
        for i in range(segments):
            a, b = ring[i], ring[(i + 1) % segments]
            if cap == 0:
                e.triangle(centre, b, a)
            else:
                e.triangle(centre, a, b)


def emit_ellipsoid(e, semi, segments):
    rings = max(3, segments // 2)
    grid = []
    for j in range(rings + 1):
        phi = math.pi * j / rings - math.pi / 2
        row = []
        for i in range(segments + 1):
            th = 2 * math.pi * i / segments
            u = (math.cos(phi) * math.cos(th), math.cos(phi) * math.sin(th), math.sin(phi))
            row.append(e.vertex((u[0] * semi[0], u[1] * semi[1], u[2] * semi[2])))
        grid.append(row)
    for j in range(rings):
        for i in range(segments):
            e.quad(grid[j][i], grid[j][i + 1], grid[j + 1][i + 1], grid[j + 1][i])


def triangulate_polygon(poly):
    """scene_mesh.cc TriangulatePolygon: fan when convex, else ear clipping."""
    n = len(poly)
    out = []
    if n < 3:
        return out

    def cross(a, b, c):
        ux, uy = poly[b][0] - poly[a][0], poly[b][1] - poly[a][1]
        vx, vy = poly[c][0] - poly[a][0], poly[c][1] - poly[a][1]
        return ux * vy - uy * vx

    area = 0.0
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        area += p[0] * q[1] - q[0] * p[1]
    idx = [i if area >= 0 else n - 1 - i for i in range(n)]
    convex = True
    for i in range(n):
        if cross(idx[i], idx[(i + 1) % n], idx[(i + 2) % n]) < -1e-12:
            convex = False
            break
    if convex:
        for i in range(1, n - 1):
            out += [idx[0], idx[i], idx[i + 1]]
        return out

    def inside(p, a, b, c):
        return cross(a, b, p) > 0 and cross(b, c, p) > 0 and cross(c, a, p) > 0

    prev = [(i + n - 1) % n for i in range(n)]
    nxt = [(i + 1) % n for i in range(n)]
    remaining, i, since_clip = n, 0, 0
    while remaining > 3:
        a, b, c = idx[prev[i]], idx[i], idx[nxt[i]]
        ear = cross(a, b, c) > 0
        if ear:
            j = nxt[nxt[i]]
            while j != prev[i] and ear:
                p = idx[j]
                if p != a and p != c:
                    if cross(idx[prev[j]], p, idx[nxt[j]]) <= 0 and inside(p, a, b, c):
                        ear = False
                j = nxt[j]
        if ear or since_clip > remaining:
            out += [a, b, c]
            nxt[prev[i]] = nxt[i]
            prev[nxt[i]] = prev[i]
            remaining -= 1
            since_clip = 0
            i = nxt[i]
        else:
            since_clip += 1
            i = nxt[i]
    out += [idx[prev[i]], idx[i], idx[nxt[i]]]
    return out


def emit_polygon(e, polygon, strip):
    if len(polygon) < 3:
        return
    idx = [e.vertex((q[0], q[1], 0.0)) for q in polygon]
    n = len(polygon)
    if strip and n % 2 == 0 and n >= 4:
        for i in range(n // 2 - 1):
            e.quad(idx[i], idx[i + 1], idx[n - 2 - i], idx[n - 1 - i])
        return
    tris = triangulate_polygon(polygon)
    for t in range(0, len(tris) - 2, 3):
        e.triangle(idx[tris[t]], idx[tris[t + 1]], idx[tris[t + 2]])


def append_object(o, color, max_segments, mesh):
    e = Emitter(o, color, mesh)
    size = o["size"]
    r = max(size[0], size[1])
    segments = min(max_segments, 6 if r < 0.4 else (8 if r < 0.8 else max_segments))
    shape = o["shape"]
    if shape == "box":
        emit_box(e, size)
    elif shape == "cylinder":
        emit_cylinder_or_cone(e, size, segments, False)
    elif shape == "cone":
        emit_cylinder_or_cone(e, size, segments, True)
    elif shape == "ellipsoid":
        emit_ellipsoid(e, size, segments)
    elif shape == "polygon":
        emit_polygon(e, o["polygon"], param(o, "strip", 0) > 0)
    else:
        raise ValueError("unknown shape %r" % shape)


def emit_windows(o, lit_fraction, glass, lit_color, dark, lit):
    """scene_mesh.cc EmitWindows: panes on the facades, lit by a seeded draw."""
    rows = int(param(o, "window_rows", 0))
    cols = int(param(o, "window_cols", 0))
    cols_side = int(param(o, "window_cols_side", 0))
    if rows <= 0 or o["shape"] != "box":
        return
    wfrac = min(max(param(o, "window_width_frac", 0.5), 0.05), 0.95)
    hfrac = min(max(param(o, "window_height_frac", 0.55), 0.05), 0.95)
    shop = param(o, "shop_front", 0) > 0
    ed, el = Emitter(o, glass, dark), Emitter(o, lit_color, lit)
    rng = Rng(derive_seed(int(o["texture_seed"]), "windows"))
    size = o["size"]
    h = [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]]
    for face in range(4):
        axis = 1 if face < 2 else 0
        sign = 1.0 if face % 2 == 0 else -1.0
        ncols = cols if axis == 1 else cols_side
        if ncols <= 0 or face == 1:
            continue
        n = [0.0, 0.0, 0.0]
        n[axis] = sign
        t = [0.0, 0.0, 0.0]
        t[1 - axis] = 1.0
        width, height = 2 * h[1 - axis], size[2]
        cw, ch = width / ncols, height / rows
        ww, wh = wfrac * cw, hfrac * ch
        # t x z . n > 0 ?  t x z = (t.y, -t.x, 0).
        ccw = (t[1] * n[0] - t[0] * n[1]) > 0

        def pane_quad(em, centre, pw, ph):
            idx = []
            for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = (centre[0] + t[0] * 0.5 * pw * su, centre[1] + t[1] * 0.5 * pw * su,
                     centre[2] + 0.5 * ph * sv)
                idx.append(em.vertex(p))
            if ccw:
                em.quad(idx[0], idx[1], idx[2], idx[3])
            else:
                em.quad(idx[0], idx[3], idx[2], idx[1])

        out = [n[i] * h[i] + 0.05 * n[i] for i in range(3)]
        for r in range(rows):
            z = -h[2] + (r + 0.55) * ch
            if shop and face == 0 and r == 0:
                em = el if rng.uniform() < lit_fraction else ed
                pane_quad(em, (out[0], out[1], out[2] - h[2] + 0.45 * ch), 0.9 * width, 0.65 * ch)
                continue
            for c in range(ncols):
                em = el if rng.uniform() < lit_fraction else ed
                off = -0.5 * width + (c + 0.5) * cw
                pane_quad(em, (out[0] + t[0] * off, out[1] + t[1] * off, out[2] + z), ww, wh)


# ---------------------------------------------------------------------------------------
# Scene building.
def norm3(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def snow_cover_of(o):
    """scene_mesh.cc Weather: the share of the condition's snow an object takes."""
    if o["type"] == "road":
        return 0.8
    if o["material"] == "foliage":
        return 0.6
    return 1.0


def tessellate(scene, a, present, segments):
    """Buckets of triangles: (material, class id, kind, snow, texture scale m) -> Mesh.

    kind: "surface", "lamp" (lamp heads and traffic-light lamps: emissive at night),
    "glass" (dark window panes), "lit" (lit window panes)."""
    buckets = {}

    def bucket(key):
        if key not in buckets:
            buckets[key] = Mesh()
        return buckets[key]

    lit_warm = (1.0, 0.82, 0.5)
    for o in scene["objects"]:
        if o["movable"] and present is not None and o["group"] not in present:
            continue
        foliage = o["material"] == "foliage"
        deciduous = param(o, "deciduous", 0) > 0
        seasonal = deciduous or param(o, "season_dependent", 0) > 0
        thing = int(param(o, "part_of", o["instance_id"]))
        color = list(o["color"])
        if foliage and seasonal:
            tree = Rng(derive_seed(int(scene["seed"]), "bare/%d" % thing))
            if deciduous and (a["foliage_density"] < 0.05 or tree.uniform() < a["bare_trees"]):
                continue
            rel = min(max(norm3(o["color"]) / norm3((0.2, 0.42, 0.12)), 0.6), 1.5)
            color = [min(c * rel, 1.0) for c in a["foliage_color"]]
        if o["material"] == "grass":
            rel = min(max(norm3(o["color"]) / norm3((0.25, 0.45, 0.15)), 0.6), 1.5)
            color = [min(c * rel, 1.0) for c in a["grass_color"]]
        is_building = o["type"] == "building"
        emissive = (not is_building) and param(o, "emissive_night", 0) > 0
        m = Mesh()
        append_object(o, color, segments, m)
        if foliage and deciduous and a["foliage_density"] < 1.0:
            rng = Rng(derive_seed(int(o["texture_seed"]), "foliage"))
            p = 0.75 * (1.0 - a["foliage_density"])
            m.triangles = [t for t in m.triangles if not rng.uniform() < p]
        material = o["material"] or "default"
        kind = "lamp" if emissive else "surface"
        snow = 0.0 if (emissive or material == "glass") else snow_cover_of(o)
        if m.triangles:
            dst = bucket((material, int(o["class_id"]), kind, snow, float(o["texture_scale_m"])))
            base = len(dst.points)
            dst.points += m.points
            dst.colors += m.colors
            dst.triangles += [(x + base, y + base, z + base) for x, y, z in m.triangles]
        if is_building:
            glass = (param(o, "window_color_r", 0.32), param(o, "window_color_g", 0.38),
                     param(o, "window_color_b", 0.45))
            can_light = param(o, "emissive_night", 0) > 0 and a["night"] > 0
            lit_color = tuple(glass[i] + (lit_warm[i] - glass[i]) * a["night"] for i in range(3))
            dark, lit = Mesh(), Mesh()
            emit_windows(o, a["lit_windows_fraction"] if can_light else 0.0, glass, lit_color, dark, lit)
            for kind_w, mw in (("glass", dark), ("lit", lit)):
                if not mw.triangles:
                    continue
                dst = bucket(("glass", int(o["class_id"]), kind_w, 0.0, 1.0))  # Panes: 1 m tiles, as VTK.
                base = len(dst.points)
                dst.points += mw.points
                dst.colors += mw.colors
                dst.triangles += [(x + base, y + base, z + base) for x, y, z in mw.triangles]
    return buckets


def make_mesh_object(name, mesh, pass_index, material):
    me = bpy.data.meshes.new(name)
    nv, nt = len(mesh.points), len(mesh.triangles)
    me.vertices.add(nv)
    me.vertices.foreach_set("co", [c for p in mesh.points for c in p])
    me.loops.add(3 * nt)
    me.loops.foreach_set("vertex_index", [i for t in mesh.triangles for i in t])
    me.polygons.add(nt)
    me.polygons.foreach_set("loop_start", list(range(0, 3 * nt, 3)))
    me.polygons.foreach_set("loop_total", [3] * nt)
    me.polygons.foreach_set("use_smooth", [True] * nt)
    attr = me.color_attributes.new("albedo", "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", [c for col in mesh.colors for c in (col[0], col[1], col[2], 1.0)])
    me.update(calc_edges=True)
    me.materials.append(material)
    ob = bpy.data.objects.new(name, me)
    ob.pass_index = pass_index
    bpy.context.scene.collection.objects.link(ob)
    return ob


def link(nt, a, b):
    nt.links.new(a, b)


def texture_factor(nt, material, scale_m):
    """A procedural brightness factor (around 1) per material: surface detail."""
    coord = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (1.0 / scale_m,) * 3
    link(nt, coord.outputs["Object"], mapping.inputs["Vector"])
    vec = mapping.outputs["Vector"]
    if material in ("brick", "paving", "roof_tiles"):
        # Brick pattern in the facade plane: (horizontal position, height).
        sep = nt.nodes.new("ShaderNodeSeparateXYZ")
        link(nt, vec, sep.inputs["Vector"])
        add = nt.nodes.new("ShaderNodeMath")
        add.operation = "ADD"
        link(nt, sep.outputs["X"], add.inputs[0])
        link(nt, sep.outputs["Y"], add.inputs[1])
        comb = nt.nodes.new("ShaderNodeCombineXYZ")
        if material == "paving":  # Flat: x, y.
            link(nt, sep.outputs["X"], comb.inputs["X"])
            link(nt, sep.outputs["Y"], comb.inputs["Y"])
        else:
            link(nt, add.outputs[0], comb.inputs["X"])
            link(nt, sep.outputs["Z"], comb.inputs["Y"])
        brick = nt.nodes.new("ShaderNodeTexBrick")
        brick.inputs["Color1"].default_value = (1.0, 1.0, 1.0, 1)
        brick.inputs["Color2"].default_value = (0.78, 0.78, 0.78, 1)
        brick.inputs["Mortar"].default_value = (1.25, 1.25, 1.25, 1)
        brick.inputs["Scale"].default_value = {"brick": 4.0, "paving": 2.0, "roof_tiles": 5.0}[material]
        brick.inputs["Mortar Size"].default_value = 0.02
        link(nt, comb.outputs["Vector"], brick.inputs["Vector"])
        return brick.outputs["Color"]
    noise = nt.nodes.new("ShaderNodeTexNoise")
    detail = {"asphalt": (6.0, 0.12), "grass": (5.0, 0.3), "foliage": (3.0, 0.35),
              "bark": (4.0, 0.3), "plaster": (2.0, 0.08), "concrete": (3.0, 0.12),
              "glass": (1.0, 0.0), "car_glass": (1.0, 0.0)}.get(material, (5.0, 0.1))
    noise.inputs["Scale"].default_value = detail[0]
    noise.inputs["Detail"].default_value = 6.0
    link(nt, vec, noise.inputs["Vector"])
    ramp = nt.nodes.new("ShaderNodeMapRange")
    ramp.inputs["To Min"].default_value = 1.0 - detail[1]
    ramp.inputs["To Max"].default_value = 1.0 + detail[1]
    link(nt, noise.outputs["Fac"], ramp.inputs["Value"])
    return ramp.outputs["Result"]


def make_material(name, material, kind, snow, scale_m, a, fog):
    """Principled BSDF on the vertex albedo x a procedural factor; snow on upward faces,
    wet darkening and gloss, emission at night, in-shader exponential fog."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "albedo"
    factor = texture_factor(nt, material, scale_m)  # The object's metres per texture tile.
    mul = nt.nodes.new("ShaderNodeMixRGB")
    mul.blend_type = "MULTIPLY"
    mul.inputs["Fac"].default_value = 1.0
    link(nt, attr.outputs["Color"], mul.inputs["Color1"])
    link(nt, factor, mul.inputs["Color2"])
    albedo = mul.outputs["Color"]
    wet = a["wetness"]
    if kind == "surface" and wet > 0:
        dark = nt.nodes.new("ShaderNodeMixRGB")
        dark.blend_type = "MULTIPLY"
        dark.inputs["Fac"].default_value = 1.0
        dark.inputs["Color2"].default_value = (1 - 0.35 * wet,) * 3 + (1,)
        link(nt, albedo, dark.inputs["Color1"])
        albedo = dark.outputs["Color"]
    if snow > 0 and a["snow_cover"] > 0:
        geo = nt.nodes.new("ShaderNodeNewGeometry")
        sep = nt.nodes.new("ShaderNodeSeparateXYZ")
        link(nt, geo.outputs["Normal"], sep.inputs["Vector"])
        rng = nt.nodes.new("ShaderNodeMapRange")
        rng.inputs["From Min"].default_value = 0.55
        rng.inputs["From Max"].default_value = 0.85
        rng.inputs["To Max"].default_value = a["snow_cover"] * snow
        rng.clamp = True
        link(nt, sep.outputs["Z"], rng.inputs["Value"])
        mix = nt.nodes.new("ShaderNodeMixRGB")
        mix.inputs["Color2"].default_value = (0.9, 0.92, 0.95, 1)
        link(nt, rng.outputs["Result"], mix.inputs["Fac"])
        link(nt, albedo, mix.inputs["Color1"])
        albedo = mix.outputs["Color"]
    link(nt, albedo, bsdf.inputs["Base Color"])
    glossy = material in ("glass", "car_glass", "car_paint", "metal")
    roughness = 0.08 if material in ("glass", "car_glass") else (0.3 if glossy else 0.75)
    if kind == "surface":
        roughness = roughness * (1 - 0.7 * wet)
    bsdf.inputs["Roughness"].default_value = roughness
    bsdf.inputs["Specular"].default_value = 0.5 + (0.3 if glossy else 0.0)
    if material == "metal":
        bsdf.inputs["Metallic"].default_value = 0.8
    night = a["night"]
    strength = 0.0
    if kind == "lamp":
        strength = 6.0 * night * max(a["street_lamps"], 0.3)
    elif kind == "lit":
        strength = 1.5 * night
    if strength > 0:
        # Full strength for camera rays, 5 % for the light they cast (lamps light the
        # street through their point lights; this keeps 16-sample images from fireflies).
        path = nt.nodes.new("ShaderNodeLightPath")
        gain = nt.nodes.new("ShaderNodeMapRange")
        gain.inputs["To Min"].default_value = 0.05 * strength
        gain.inputs["To Max"].default_value = strength
        link(nt, path.outputs["Is Camera Ray"], gain.inputs["Value"])
        link(nt, attr.outputs["Color"] if kind == "lit" else albedo, bsdf.inputs["Emission"])
        link(nt, gain.outputs["Result"], bsdf.inputs["Emission Strength"])
    shader = bsdf.outputs["BSDF"]
    if fog["density"] > 0:
        shader = fog_mix(nt, shader, fog)
    link(nt, shader, out.inputs["Surface"])
    return mat


def fog_mix(nt, shader, fog):
    """Mixes `shader` towards the airlight by 1 - exp(-k d) for camera rays (d = distance
    from the camera to the shading point): exponential fog as in VTK's post-process."""
    cam = nt.nodes.new("ShaderNodeCameraData")
    mul = nt.nodes.new("ShaderNodeMath")
    mul.operation = "MULTIPLY"
    mul.inputs[1].default_value = -fog["density"]
    link(nt, cam.outputs["View Distance"], mul.inputs[0])
    ex = nt.nodes.new("ShaderNodeMath")
    ex.operation = "EXPONENT"
    link(nt, mul.outputs[0], ex.inputs[0])
    inv = nt.nodes.new("ShaderNodeMath")
    inv.operation = "SUBTRACT"
    inv.inputs[0].default_value = 1.0
    link(nt, ex.outputs[0], inv.inputs[1])
    path = nt.nodes.new("ShaderNodeLightPath")
    gate = nt.nodes.new("ShaderNodeMath")
    gate.operation = "MULTIPLY"
    link(nt, inv.outputs[0], gate.inputs[0])
    link(nt, path.outputs["Is Camera Ray"], gate.inputs[1])
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = tuple(fog["color"]) + (1,)
    em.inputs["Strength"].default_value = fog["strength"]
    mix = nt.nodes.new("ShaderNodeMixShader")
    link(nt, gate.outputs[0], mix.inputs["Fac"])
    link(nt, shader, mix.inputs[1])
    link(nt, em.outputs["Emission"], mix.inputs[2])
    return mix.outputs["Shader"]


def setup_world(a, fog):
    """Nishita sky for the sun's position (day), mixed towards a uniform grey by overcast
    and a dark blue by night; a sun lamp for direct light."""
    scene = bpy.context.scene
    world = bpy.data.worlds.new("janus_world")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputWorld")
    day = 1.0 - a["night"]
    el = math.radians(a["sun_elevation_deg"])
    az = math.radians(a["sun_azimuth_deg"])
    sky = nt.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "NISHITA"
    sky.sun_disc = False
    sky.sun_elevation = max(el, math.radians(0.5))
    # Nishita's rotation is counter-clockwise from +y (north) seen from above; azimuth
    # is clockwise from north.
    sky.sun_rotation = -az
    sky.air_density = 1.0
    sky.dust_density = 1.0 + 4.0 * a["overcast"]
    bg_sky = nt.nodes.new("ShaderNodeBackground")
    bg_sky.inputs["Strength"].default_value = 0.18 * a["sky_intensity"] * day
    link(nt, sky.outputs["Color"], bg_sky.inputs["Color"])
    grey = nt.nodes.new("ShaderNodeBackground")
    h = a["horizon_color"]
    g = [0.5 * (0.8 + h[i]) for i in range(3)] if a["overcast"] > 0 else h
    night_col = (0.004, 0.005, 0.012)
    col = [day * g[i] + a["night"] * night_col[i] for i in range(3)]
    grey.inputs["Color"].default_value = tuple(col) + (1,)
    grey.inputs["Strength"].default_value = (0.6 * a["sky_intensity"]) * day + 1.0 * a["night"]
    mix = nt.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = min(1.0, a["overcast"] + a["night"])
    link(nt, bg_sky.outputs["Background"], mix.inputs[1])
    link(nt, grey.outputs["Background"], mix.inputs[2])
    shader = mix.outputs["Shader"]
    if fog["density"] > 0:
        # The sky behind 300 m of fog, as VTK's post-process does.
        t = math.exp(-fog["density"] * 300.0)
        em = nt.nodes.new("ShaderNodeBackground")
        em.inputs["Color"].default_value = tuple(fog["color"]) + (1,)
        em.inputs["Strength"].default_value = fog["strength"]
        path = nt.nodes.new("ShaderNodeLightPath")
        gate = nt.nodes.new("ShaderNodeMath")
        gate.operation = "MULTIPLY"
        gate.inputs[0].default_value = 1.0 - t
        link(nt, path.outputs["Is Camera Ray"], gate.inputs[1])
        fmix = nt.nodes.new("ShaderNodeMixShader")
        link(nt, gate.outputs[0], fmix.inputs["Fac"])
        link(nt, shader, fmix.inputs[1])
        link(nt, em.outputs["Background"], fmix.inputs[2])
        shader = fmix.outputs["Shader"]
    link(nt, shader, out.inputs["Surface"])

    sun_up = min(max(a["sun_elevation_deg"] / 8.0 + 0.5, 0.0), 1.0)
    sun_i = a["sun_intensity"] * (1 - a["overcast"]) * day * sun_up
    if sun_i > 0:
        light = bpy.data.lights.new("sun", "SUN")
        light.energy = 2.4 * sun_i
        light.color = tuple(a["sun_color"])
        light.angle = math.radians(0.8)
        ob = bpy.data.objects.new("sun", light)
        d = (math.cos(el) * math.sin(az), math.cos(el) * math.cos(az), math.sin(el))
        # A sun lamp shines along its local -z: point -z away from the sun direction d.
        ob.rotation_mode = "QUATERNION"
        from mathutils import Vector
        ob.rotation_quaternion = Vector(d).to_track_quat("Z", "Y")
        scene.collection.objects.link(ob)


def setup_lights(scene_data, a):
    """Street lamps as point lights; place_lamps switches on the nearest per frame."""
    lamps = []
    if a["night"] <= 0 or a["street_lamps"] <= 0:
        return lamps
    for i, l in enumerate(scene_data.get("lights", [])):
        light = bpy.data.lights.new("lamp_%d" % i, "POINT")
        light.energy = 25.0 * l["intensity"] * a["night"] * a["street_lamps"]
        light.color = tuple(l["color"])
        light.shadow_soft_size = 0.15
        light.use_custom_distance = True
        light.cutoff_distance = max(5.0, 2.0 * l["range_m"])
        ob = bpy.data.objects.new("lamp_%d" % i, light)
        ob.location = tuple(l["position"])
        bpy.context.scene.collection.objects.link(ob)
        lamps.append(ob)
    return lamps


def place_lamps(lamps, fr, count):
    """Renders only the `count` lamps nearest to a point 15 m ahead of the camera (as VTK
    does): Cycles 3.4 samples one light at random, so far lamps would only add noise."""
    if not lamps:
        return
    r = quat_to_matrix(fr["world_from_camera"]["q"])
    t = fr["world_from_camera"]["t"]
    probe = [t[i] + 15.0 * r[i][2] for i in range(3)]
    order = sorted(range(len(lamps)), key=lambda i: sum((lamps[i].location[k] - probe[k]) ** 2 for k in range(3)))
    on = set(order[:count])
    for i, ob in enumerate(lamps):
        ob.hide_render = i not in on


def set_camera(cam_ob, fr, near, far):
    """OpenCV K and world_from_camera (x right, y down, z forward) -> Blender camera
    (looks along -z, y up): horizontal sensor fit, lens from fx, shift from (cx, cy),
    pixel aspect from fy / fx."""
    from mathutils import Matrix
    scene = bpy.context.scene
    w, h = int(fr["width"]), int(fr["height"])
    fx, fy, cx, cy = fr["fx"], fr["fy"], fr["cx"], fr["cy"]
    cam = cam_ob.data
    scene.render.resolution_x = w
    scene.render.resolution_y = h
    scene.render.resolution_percentage = 100
    if fx >= fy:
        scene.render.pixel_aspect_x, scene.render.pixel_aspect_y = 1.0, fx / fy
    else:
        scene.render.pixel_aspect_x, scene.render.pixel_aspect_y = fy / fx, 1.0
    ycor = scene.render.pixel_aspect_y / scene.render.pixel_aspect_x
    cam.sensor_fit = "HORIZONTAL"
    cam.sensor_width = 36.0
    cam.lens = fx * cam.sensor_width / w
    cam.shift_x = 0.5 - cx / w
    cam.shift_y = (cy - 0.5 * h) * ycor / w
    cam.clip_start = near
    # Cycles clips by ray length; janus clips planar z at `far` (in janus, after reading
    # the depth), so the far end here covers the frustum's corners.
    corner = math.sqrt(1.0 + (max(cx, w - cx) / fx) ** 2 + (max(cy, h - cy) / fy) ** 2)
    cam.clip_end = far * corner * 1.01
    r = quat_to_matrix(fr["world_from_camera"]["q"])
    t = fr["world_from_camera"]["t"]
    m = Matrix(((r[0][0], -r[0][1], -r[0][2], t[0]),
                (r[1][0], -r[1][1], -r[1][2], t[1]),
                (r[2][0], -r[2][1], -r[2][2], t[2]),
                (0.0, 0.0, 0.0, 1.0)))
    cam_ob.matrix_world = m


def place_headlight(ob, fr):
    """At the vehicle's (2, 0, 0.7) aimed at (14, 0, 0) (vehicle frame: x forward, z up);
    without a vehicle pose, 0.9 m below and 0.5 m ahead of the camera, aimed 12 m ahead."""
    from mathutils import Vector
    if fr.get("world_from_vehicle") is not None:
        r = quat_to_matrix(fr["world_from_vehicle"]["q"])
        t = fr["world_from_vehicle"]["t"]
        pos = Vector(mat_vec(r, (2.0, 0.0, 0.7))) + Vector(t)
        target = Vector(mat_vec(r, (14.0, 0.0, 0.0))) + Vector(t)
    else:
        r = quat_to_matrix(fr["world_from_camera"]["q"])
        eye = Vector(fr["world_from_camera"]["t"])
        fwd = Vector((r[0][2], r[1][2], r[2][2]))
        up = -Vector((r[0][1], r[1][1], r[2][1]))
        pos = eye - 0.9 * up + 0.5 * fwd
        target = pos + 12.0 * fwd - 0.7 * up
    ob.location = pos
    ob.rotation_mode = "QUATERNION"
    # A spot shines along its local -z.
    ob.rotation_quaternion = (pos - target).to_track_quat("Z", "Y")


def render_to(path):
    scene = bpy.context.scene
    scene.render.filepath = path
    result = bpy.ops.render.render(write_still=True)
    if "FINISHED" not in result:
        raise RuntimeError("render of %s did not finish: %r" % (path, result))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        raise SystemExit("usage: blender -b --python render_scene.py -- JOB.json")
    with open(argv[0], "r", encoding="utf-8") as f:
        job = json.load(f)
    with open(job["scene_json"], "r", encoding="utf-8") as f:
        scene_data = json.load(f)
    a = job["appearance"]
    present = None if job["present_groups"] is None else set(job["present_groups"])
    opts = job["options"]

    scene = bpy.context.scene
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    light_level = (1 - a["night"]) + a["night"] * 0.06
    fog = {"density": a["fog_density"], "color": a["fog_color"], "strength": 0.9 * light_level}

    buckets = tessellate(scene_data, a, present, int(opts["segments"]))
    materials = {}
    for key in sorted(buckets):
        material, class_id, kind, snow, scale_m = key
        mkey = (material, kind, snow, scale_m)
        if mkey not in materials:
            materials[mkey] = make_material("m_%s_%s_%g_%g" % mkey, material, kind, snow, scale_m, a, fog)
        make_mesh_object("o_%s_%d_%s_%g_%g" % key, buckets[key], class_id + 1, materials[mkey])
    setup_world(a, fog)
    lamps = setup_lights(scene_data, a)

    # The vehicle's headlights at night: a spot at the vehicle front, 0.7 m up, aimed at
    # the road 14 m ahead (as VTK), moved with each frame's world_from_vehicle.
    headlight = None
    if a["night"] > 0 and a["headlights"] > 0:
        spot = bpy.data.lights.new("headlight", "SPOT")
        spot.energy = 250.0 * a["night"] * a["headlights"]
        spot.color = (1.0, 0.95, 0.85)
        spot.spot_size = math.radians(56.0)
        spot.spot_blend = 0.6
        spot.shadow_soft_size = 0.1
        headlight = bpy.data.objects.new("headlight", spot)
        scene.collection.objects.link(headlight)

    cam_ob = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(cam_ob)
    scene.camera = cam_ob

    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.render.use_persistent_data = True
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.seed = int(opts["seed"])
    scene.render.threads_mode = "FIXED" if int(opts["threads"]) > 0 else "AUTO"
    if int(opts["threads"]) > 0:
        scene.render.threads = int(opts["threads"])
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.render.film_transparent = False
    scene.display_settings.display_device = "sRGB"
    scene.view_settings.view_transform = "Standard"
    scene.cycles.use_denoising = False  # Debian's Blender 3.4 has no OpenImageDenoise.
    scene.cycles.sample_clamp_indirect = 3.0  # Fewer fireflies at few samples.
    vl = scene.view_layers[0]
    vl.use_pass_combined = True
    vl.use_pass_z = True
    vl.use_pass_object_index = True
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    near, far = float(opts["near_clip_m"]), float(opts["far_clip_m"])
    bounces = int(opts["max_bounces"])

    for i, fr in enumerate(job["frames"]):
        set_camera(cam_ob, fr, near, far)
        if headlight is not None:
            place_headlight(headlight, fr)
        place_lamps(lamps, fr, int(opts["max_lamp_lights"]))
        # rgb: `samples` samples, the normal pixel filter, full light paths.
        scene.cycles.samples = int(opts["samples"])
        scene.cycles.filter_width = 1.5
        scene.cycles.max_bounces = bounces
        render_to(fr["rgb_exr"])
        # data: one sample through each pixel centre, no bounces: exact depth and index.
        scene.cycles.samples = 1
        scene.cycles.filter_width = 0.01
        scene.cycles.max_bounces = 0
        render_to(fr["data_exr"])
        print("JANUS_FRAME_DONE %d" % i, flush=True)


main()
