"""The allocator setting the Q-learners make: applied once per process, effective on glibc."""

import platform
import sys

from learners.allocator import keep_freed_memory


def test_keep_freed_memory_is_set_once_and_takes_on_glibc():
    applied = keep_freed_memory()
    assert keep_freed_memory() is applied
    if sys.platform == "linux" and platform.libc_ver()[0] == "glibc":
        assert applied
