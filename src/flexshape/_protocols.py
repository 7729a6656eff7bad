"""``isinstance`` against a runtime-checkable protocol, at a fraction of :mod:`typing`'s cost.

On Python 3.11 ``isinstance(obj, Protocol)`` collects the protocol's members
from its whole MRO on every call (about 50 µs for :class:`~flexshape.plants.base.Plant`,
half of scoring a modal move).  :func:`conforms` collects them once per
protocol and then asks the object for each, by typing's own rule for a
protocol with data members: every member present, and no method set to None.
"""

from __future__ import annotations

from functools import lru_cache

__all__ = ["conforms", "protocol_members"]

#: What typing (3.11) does not count as a protocol member, besides names starting with ``_abc_``.
_BOOKKEEPING = frozenset(
    {
        "__abstractmethods__", "__annotations__", "__weakref__", "_is_protocol", "_is_runtime_protocol", "__dict__",
        "__args__", "__slots__", "__next_in_mro__", "__parameters__", "__origin__", "__orig_bases__", "__extra__",
        "__tree_hash__", "__doc__", "__subclasshook__", "__init__", "__new__", "__module__", "__qualname__",
        "_MutableMapping__marker", "_gorg", "__protocol_attrs__", "__non_callable_proto_members__", "__type_params__",
    }
)  # fmt: skip


@lru_cache(maxsize=64)
def protocol_members(protocol: type) -> tuple[tuple[str, bool], ...]:
    """``(name, is_method)`` of every member of ``protocol`` and of its protocol bases, sorted by name.

    >>> from typing import Protocol
    >>> class Named(Protocol):
    ...     name: str
    ...     def rename(self, new: str) -> None: ...
    >>> protocol_members(Named)
    (('name', False), ('rename', True))
    """
    members: dict[str, bool] = {}
    for base in protocol.__mro__[:-1]:  # not object
        if base.__name__ in ("Protocol", "Generic"):
            continue
        for name in [*vars(base), *getattr(base, "__annotations__", {})]:
            if name not in _BOOKKEEPING and not name.startswith("_abc_"):
                members[name] = members.get(name, False) or callable(getattr(protocol, name, None))
    return tuple(sorted(members.items()))


def conforms(obj: object, protocol: type) -> bool:
    """``isinstance(obj, protocol)`` for a runtime-checkable ``protocol`` with data members.

    >>> from typing import Protocol, runtime_checkable
    >>> @runtime_checkable
    ... class Named(Protocol):
    ...     name: str
    >>> class Thing:
    ...     name = "a"
    >>> conforms(Thing(), Named), conforms(3, Named)
    (True, False)
    """
    for name, is_method in protocol_members(protocol):
        if not hasattr(obj, name) or (is_method and getattr(obj, name) is None):
            return False
    return True
