"""The packed per-sphere record: the columns of ``P``.

The pair kernel works in *cell order*: at every neighbour rebuild the spheres are ranked by
cell (:mod:`discrete.dem.neighbours`), and the data the pair loop reads is packed into one
row per rank, ``P[s] = (x, y, z, radius, vx, vy, vz, mass, wx, wy, wz, code)`` with
``code = 2 material + immobile`` (:data:`P_WIDTH` doubles, 96 bytes), so a neighbour's data
is one or two cache lines and neighbours in space are near in memory.  The three components
of a vector are adjacent: ``P[s, COL_VX + a]`` is component ``a`` of the velocity.

The kernels index the columns by these names; numba reads module-level integers as
compile-time constants, so a name costs nothing over the number.
"""

#: position
COL_X = 0
COL_Y = 1
COL_Z = 2
#: radius
COL_RADIUS = 3
#: velocity
COL_VX = 4
COL_VY = 5
COL_VZ = 6
#: mass
COL_MASS = 7
#: angular velocity
COL_WX = 8
COL_WY = 9
COL_WZ = 10
#: ``2 material + immobile`` (a double holding an integer): ``int(P[s, COL_CODE]) >> 1`` is
#: the material, ``& 1`` the immobile flag.  The last column.
COL_CODE = 11

#: doubles per packed sphere record
P_WIDTH = 12
