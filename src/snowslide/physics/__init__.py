"""The physics as small compiled laws, one equation each (STYLE §5)."""

from snowslide import _jitcache  # noqa: F401  (before any @njit)

# The laws' revision: raised when a law changes what a run of the same
# scenario gives, so a sweep's runs made under the old laws (found by the hash
# of their scenario and this) are run again. 2: the roof interface follows its
# contact's temperature (State.contact_c), not the base particle's mean. 3: a
# particle sunk into a snow cover ploughs (physics.ground.plough_force). 4:
# a snow cover is pressed down at most its compaction depth
# (ground.compaction_depth), below which the ground carries the load. 5: the
# heat of drained water leaves the slabs that held it, and a grain that has
# melted away exchanges no more heat (simulate.thermal).
REVISION = 5
