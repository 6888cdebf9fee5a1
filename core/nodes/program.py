"""Shader programs: what a material's node tree computes per hit, as op-code rows over a
small register file, plus a constant table and the images it reads.

`ProgramBuilder` folds as it goes: an op whose operands are all constants is evaluated
at once (with the reference interpreter's own op), so a program only holds what depends
on the hit, and a tree that does not depend on it yields a constant instead."""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import SceneError
from . import codes as c
from .reference import apply, run

MAX_REGISTERS = 256


@dataclass
class ShaderProgram:
    code: np.ndarray             # (ops, codes.ROW) int64
    consts: np.ndarray           # float64 constant table
    registers: int
    output: int                  # the register holding the result
    images: tuple = ()           # core.ImageTexture, indexed by IMAGE rows' k
    name: str = ""

    def __post_init__(self):
        self.code = np.ascontiguousarray(self.code, dtype=np.int64).reshape(-1, c.ROW)
        self.consts = np.ascontiguousarray(self.consts, dtype=np.float64).reshape(-1)
        if not 0 <= self.output < self.registers <= MAX_REGISTERS or len(self.code) == 0:
            raise SceneError(f"shader program {self.name!r}: {len(self.code)} ops, "
                             f"{self.registers} registers, output {self.output}: malformed")
        if not np.all(np.isfinite(self.consts)):
            raise SceneError(f"shader program {self.name!r}: constants must be finite")

    def lookup_hits(self, uv, position, normal, attribute=None) -> np.ndarray:
        """The result at hits; `attribute` the hits' values array (codes.HIT_COLUMNS)."""
        return run(self, uv, position, normal, attribute)

    def _reads(self, subs) -> bool:
        code = self.code
        return bool(np.any((code[:, c.OP] == c.INPUT) & np.isin(code[:, c.SUB], subs)))

    @property
    def reads_attribute(self) -> bool:
        return self._reads([c.IN_ATTRIBUTE])

    @property
    def reads_object(self) -> bool:
        """Reads Object Info of the hit's object (codes.OBJECT_INPUTS)."""
        return self._reads(list(c.OBJECT_INPUTS))

    @cached_property
    def packed_images(self) -> tuple[np.ndarray, np.ndarray]:
        """All images flat in one float64 array, and (offset, height, width) per image:
        the compiled interpreter's view of `images`."""
        meta = np.zeros((max(len(self.images), 1), 3), np.int64)
        flat, at = [np.zeros(3)], 0
        for i, texture in enumerate(self.images):
            h, w, _ = texture.pixels.shape
            meta[i] = (at, h, w)
            flat.append(texture.pixels.astype(np.float64).ravel())
            at += h * w * 3
        return np.concatenate(flat[1:] or flat), meta


@dataclass(frozen=True)
class Val:
    """A value in the program being built: a constant (3,) row, or a register."""
    const: tuple | None = None
    reg: int = -1

    @property
    def is_const(self) -> bool:
        return self.const is not None


@dataclass
class ProgramBuilder:
    rows: list = field(default_factory=list)
    consts: list = field(default_factory=list)
    images: list = field(default_factory=list)
    registers: int = 0
    _const_regs: dict = field(default_factory=dict)

    @staticmethod
    def constant(value) -> Val:
        v = np.asarray(value, dtype=np.float64).ravel()
        v = np.repeat(v, 3) if v.size == 1 else v[:3]      # a float is grey, as in Cycles
        return Val(const=tuple(float(x) for x in v))

    def table(self, values) -> int:
        """Put constants (a baked ramp, a matrix) in the table; their offset."""
        at = len(self.consts)
        self.consts.extend(np.asarray(values, dtype=np.float64).ravel().tolist())
        return at

    def image(self, texture) -> int:
        self.images.append(texture)
        return len(self.images) - 1

    def input(self, which: int) -> Val:
        return self._emit([c.INPUT, which, 0], [], 0)

    def reads_inputs(self, v: Val, subs) -> bool:
        """True when register value v depends on an INPUT op of one of `subs`."""
        if v is None or v.is_const:
            return False
        by_dst = {row[2]: row for row in self.rows}
        seen, todo = set(), [v.reg]
        while todo:
            reg = todo.pop()
            if reg in seen or reg not in by_dst:
                continue
            seen.add(reg)
            row = by_dst[reg]
            if row[c.OP] == c.INPUT and row[c.SUB] in subs:
                return True
            todo.extend(r for r in row[c.A:c.K] if r >= 0)
        return False

    def op(self, code: int, sub: int, operands, k: int = 0) -> Val:
        """One op; evaluated right away when every operand is a constant."""
        if len(operands) != c.ARITY[code]:
            raise ValueError(f"shader program: op {code} takes {c.ARITY[code]} operands, "
                             f"got {len(operands)}")
        if code != c.IMAGE and all(v.is_const for v in operands):
            return self._fold(code, sub, operands, k)
        return self._emit([code, sub, 0], operands, k)

    def _fold(self, code, sub, operands, k) -> Val:
        row = np.full(c.ROW, -1, np.int64)
        row[c.OP], row[c.SUB], row[c.DST], row[c.K] = code, sub, len(operands), k
        row[c.A:c.A + len(operands)] = range(len(operands))
        regs = [np.array([v.const]) for v in operands] + [None]
        # Only tables, matrices and bricks read the constant table; other ops need no copy.
        reads_table = code in (c.TABLE, c.AFFINE, c.BRICK)
        probe = _Folding(np.array(self.consts) if reads_table else None)
        return Val(const=tuple(float(x) for x in apply(row, regs, probe, None, 1)[0]))

    def _emit(self, head, operands, k) -> Val:
        regs = [self._register_of(v) for v in operands]
        dst = self._new_register()
        row = [head[0], head[1], dst] + regs + [-1] * (6 - len(regs)) + [k]
        self.rows.append(row)
        return Val(reg=dst)

    def _register_of(self, v: Val) -> int:
        if not v.is_const:
            return v.reg
        if v.const not in self._const_regs:
            at = self.table(v.const)
            self._const_regs[v.const] = self._emit([c.CONST, 0, 0], [], at).reg
        return self._const_regs[v.const]

    def _new_register(self) -> int:
        if self.registers >= MAX_REGISTERS:
            raise SceneError(f"shader program: more than {MAX_REGISTERS} values")
        self.registers += 1
        return self.registers - 1

    def finish(self, out: Val, name: str = "") -> ShaderProgram | None:
        """The program computing `out`, or None when `out` is a constant."""
        if out.is_const:
            return None
        return ShaderProgram(np.array(self.rows, np.int64), np.array(self.consts or [0.0]),
                             self.registers, out.reg, tuple(self.images), name)


@dataclass
class _Folding:
    """What `apply` reads of a program while folding: the constant table so far."""
    consts: np.ndarray
    images: tuple = ()


def scaled_program(program: ShaderProgram, weight) -> ShaderProgram:
    """The program's result times a per-channel weight (a BSDF's diffuse share)."""
    w = np.asarray(weight, dtype=np.float64).reshape(-1)
    w = np.repeat(w, 3) if w.size == 1 else w[:3]
    if np.allclose(w, 1.0):
        return program
    at = len(program.consts)
    const_reg, out = program.registers, program.registers + 1
    rows = np.full((2, c.ROW), -1, np.int64)
    rows[0, [c.OP, c.SUB, c.DST, c.K]] = (c.CONST, 0, const_reg, at)
    rows[1, [c.OP, c.SUB, c.DST, c.K]] = (c.VMATH, c.VMATH_OPS.index("MULTIPLY"), out, 0)
    rows[1, [c.A, c.B, c.C, c.D]] = (program.output, const_reg, const_reg, const_reg)
    return ShaderProgram(np.vstack([program.code, rows]), np.concatenate([program.consts, w]),
                         program.registers + 2, out, program.images, program.name)
