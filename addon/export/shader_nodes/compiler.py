"""Blender shader nodes → core shader programs. Each socket value becomes a Val of the
program builder: constants (and everything per object, read from the ObjectContext) fold
away, what depends on the hit (UV, position, textures) becomes op-code rows. With
`object_inputs`, Object Info is read per hit instead (the object inputs of core/nodes), so
that every instance shares the material.

A node that is not supported is named in the report and its socket's own value is used.
docs/blender-mapping.md lists the nodes and how each maps."""
from __future__ import annotations

import numpy as np

from ....core import CheckerTexture
from ....core.nodes import ProgramBuilder, Val
from ....core.nodes import codes as c
from .graph import GroupCycle, source_of
from .context import ObjectContext
from .handlers import HANDLERS

FLOAT_TYPES = {"VALUE", "INT", "BOOLEAN"}
_IN_PROGRESS = object()         # a memo entry while its node's inputs are compiled


class NodeCompiler:
    def __init__(self, warn, context: ObjectContext | None, images, attributes=None,
                 baked=None, object_inputs: bool = False):
        self.warn = warn
        # Object Info read per hit (program inputs, one material for every instance) rather
        # than folded from `context` (a material per instance).
        self.object_inputs = object_inputs and context is not None
        # Baked ramps and curves by node: per-instance compiles of one tree reuse them
        # (256 RNA evaluations each would dominate the export of many instances).
        self.baked = baked if baked is not None else {}
        self.attributes = attributes if attributes is not None else []
        self.context = context
        self.images = images            # Blender image → core texture (the caller's cache)
        self.b = ProgramBuilder()
        self._memo: dict = {}

    # -- sockets ---------------------------------------------------------------------------
    def socket(self, socket, stack=()) -> Val:
        """The value of an input socket, as the socket's type wants it."""
        if socket.is_linked and not socket.links[0].is_valid:    # closes a cycle
            link = socket.links[0]
            self.warn(f"the link from {link.from_node.name!r} to {link.to_node.name!r} "
                      f"{socket.name} is invalid (it closes a cycle of shader nodes, which "
                      f"Blender draws red) and is left out, as Cycles leaves it out: "
                      f"remove it")
        try:
            src = source_of(socket, stack)
        except GroupCycle as cycle:
            self.warn(f"node group {cycle} contains itself; its input's own value is used")
            return self.default(socket)
        if src.node is None:
            return self.default(src.default)
        if src.node.bl_idname not in HANDLERS:
            self.warn(f"shader node {src.node.bl_idname} ({src.node.name!r}) feeding "
                      f"{socket.node.name!r} {socket.name} is not supported; the unlinked "
                      f"value of {socket.name} is used")
            return self.default(socket)
        key = (src.node.as_pointer(), src.output.identifier,
               tuple(g.as_pointer() for g in src.stack))
        if self._memo.get(key, 0) is _IN_PROGRESS:     # a node that feeds itself
            self.warn(f"shader nodes link in a cycle through {src.node.name!r} (feeding "
                      f"{socket.node.name!r} {socket.name}); the unlinked value of "
                      f"{socket.name} is used: remove one of the links of the cycle")
            return self.default(socket)
        if key not in self._memo:
            self._memo[key] = _IN_PROGRESS
            self._memo[key] = self.node_output(src)
        value = self._memo[key]
        if value is None:                   # unsupported: named in the report already
            return self.default(socket)
        return self.convert(value, src.output.type, socket.type)

    def default(self, socket) -> Val:
        value = getattr(socket, "default_value", 0.0)
        if isinstance(value, (int, float, bool)):
            return self.b.constant(float(value))
        return self.b.constant(list(value)[:3])

    def convert(self, v: Val, from_type: str, to_type: str) -> Val:
        """Cycles' implicit conversions: colour → float is luminance, vector → float the
        average; a float becomes a grey colour or a vector of three equal parts."""
        if to_type in FLOAT_TYPES and from_type == "RGBA":
            return self.b.op(c.TO_FLOAT, c.COLOR_TO_FLOAT, [v])
        if to_type in FLOAT_TYPES and from_type == "VECTOR":
            return self.b.op(c.TO_FLOAT, c.VECTOR_TO_FLOAT, [v])
        return v

    def input(self, node, name, stack) -> Val:
        return self.socket(node.inputs[name], stack)

    # -- nodes -----------------------------------------------------------------------------
    def node_output(self, src) -> Val:
        if getattr(src.node, "mute", False):
            return self._muted(src)
        return HANDLERS[src.node.bl_idname](self, src.node, src.output, src.stack)

    def _muted(self, src) -> Val:
        """A muted node passes its first input of the output's type through."""
        for s in src.node.inputs:
            if s.type == src.output.type:
                return self.socket(s, src.stack)
        return self.b.constant(0.0)

    def mesh_attribute(self, name: str) -> Val:
        """The mesh's colour attribute `name` ("" = the render one) at the hit. One per
        scene: the first asked for; others read it too (reported)."""
        if not self.attributes:
            self.attributes.append(name)
        elif self.attributes[0] != name:
            self.warn(f"attribute {name!r}: Whitted reads one colour attribute per scene; "
                      f"{self.attributes[0]!r} is used")
        return self.b.input(c.IN_ATTRIBUTE)

    def reads_object_inputs(self, v: Val) -> bool:
        """Whether v depends on Object Info read per hit."""
        return self.object_inputs and self.b.reads_inputs(v, c.OBJECT_INPUTS)

    def needs_object(self) -> ObjectContext:
        """The object being shaded; reading it makes the material per instance."""
        if self.context is None:
            raise LookupError("no object")
        self.context.used = True
        return self.context

    # -- results ---------------------------------------------------------------------------
    def constant_of(self, v: Val):
        return None if v is None or not v.is_const else np.array(v.const)

    def program(self, v: Val, name: str):
        """The per-hit program of v; a plain image on the UV map stays an ImageTexture
        (the file path is kept, and the lookup is the same)."""
        program = self.b.finish(v, name)
        code = program.code
        last = code[-1]
        if program.output != last[c.DST] or code[0, c.OP] != c.INPUT \
                or code[0, c.SUB] != c.IN_UV:
            return program
        if len(code) == 2 and last[c.OP] == c.IMAGE:
            return program.images[last[c.K]]
        if last[c.OP] == c.CHECKER and last[c.SUB] == 0 and len(code) == 5:
            # A checker on the UV map with constant inputs: core's own CheckerTexture,
            # which paints its color2 where Blender paints Color1.
            color = lambda reg: program.consts[code[reg, c.K]:code[reg, c.K] + 3]
            return CheckerTexture(color1=tuple(color(last[c.C])), color2=tuple(color(last[c.B])),
                                  scale=max(float(color(last[c.D])[0]), 1e-6))
        return program
