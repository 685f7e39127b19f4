"""Keys (bots) by the square cell of their latest position, to find the ones near a point.

The centre checks every pose of every bot against the bots around it (footprint contacts,
queues). Against all of them that is N^2 pairs: 200,000 a second for 100 bots at 20 poses/s.
With cells at least as large as the farthest reach checked, the bots within that reach of a
point are all in its cell or the eight around it.
"""
import math


class SpatialGrid:
    def __init__(self, cell):
        if not (math.isfinite(cell) and cell > 0.0):
            raise ValueError("spatial grid cell must be finite and > 0, got %r" % (cell,))
        self.cell = float(cell)
        self._cells = {}        # (i, j) -> set of keys
        self._where = {}        # key -> (i, j)

    def _cell_of(self, x, y):
        return int(math.floor(x / self.cell)), int(math.floor(y / self.cell))

    def move(self, key, x, y):
        """key is now at (x, y) (finite)."""
        cell = self._cell_of(x, y)
        old = self._where.get(key)
        if old == cell:
            return
        if old is not None:
            members = self._cells[old]
            members.discard(key)
            if not members:
                del self._cells[old]
        self._cells.setdefault(cell, set()).add(key)
        self._where[key] = cell

    def near(self, x, y):
        """The keys whose cell is (x, y)'s or one of the eight around it, sorted: every key
        within one cell size of (x, y), and some a little farther."""
        i, j = self._cell_of(x, y)
        found = []
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                found.extend(self._cells.get((i + di, j + dj), ()))
        return sorted(found)
