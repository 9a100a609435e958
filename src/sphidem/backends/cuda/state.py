"""The fluid's state on a GPU: :class:`DeviceFluidState`, a FluidState whose arrays live on the device.

Its arrays (:data:`STATE`, and the boundary particles' x, v, normal, ghost, body) are device
arrays; host code that reads one gets a copy (refreshed once per change, so at most once per
step), and host code that assigns one sends it to the device. Host code must not change them in
place. The backend (:class:`~sphidem.backends.cuda.fluid.CudaFluid`) marks what its kernels
change (:meth:`DeviceFluidState.mark_stale`, :meth:`DeviceFluidState.bound_moved`).
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
from numba import cuda

from ...precision import INDEX, REAL
from ...sph.state import FLUID_ARRAYS, FluidState

STATE = FLUID_ARRAYS + ("bound_rho", "bound_acc", "bound_wet", "bound_rho_prev")
"""The FluidState arrays held on the device (with the boundary particles' x, v, normal, ghost, body;
``bound_id`` stays on the host: no kernel reads it)."""

BOUND_KEYS = (("x", "bx", REAL), ("v", "bv", REAL), ("normal", "bnormal", REAL), ("ghost", "bghost", REAL),
              ("body", "bbody", INDEX))

class _OnDevice:
    """A state array of :class:`DeviceFluidState`: on the device once the state is uploaded; a
    host read copies it back (once per change), a host assignment copies it to the device."""

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        d = obj.__dict__
        host = d.setdefault("_host", {})
        dev = d.get("_dev")
        if dev is not None and self.name in d["_stale"]:
            host[self.name] = dev[self.name].copy_to_host()
            d["_stale"].discard(self.name)
        return host.get(self.name)

    def __set__(self, obj, value):
        d = obj.__dict__
        d.setdefault("_host", {})[self.name] = value
        d.setdefault("_stale", set()).discard(self.name)
        if d.get("_dev") is not None and value is not None:
            d["_dev"][self.name] = cuda.to_device(np.ascontiguousarray(value))


class DeviceFluidState(FluidState):
    """A :class:`~sphidem.sph.state.FluidState` whose arrays live on the device (module text)."""

    fluid_x = _OnDevice()
    fluid_v = _OnDevice()
    fluid_rho = _OnDevice()
    fluid_acc = _OnDevice()
    fluid_id = _OnDevice()
    fluid_v_prev = _OnDevice()
    fluid_rho_prev = _OnDevice()
    bound_rho_prev = _OnDevice()
    bound_rho = _OnDevice()
    bound_acc = _OnDevice()
    bound_wet = _OnDevice()

    @classmethod
    def of(cls, state: FluidState) -> "DeviceFluidState":
        """``state`` on the device: its arrays are sent there, and its host objects (the
        boundary particles, the counters) are taken over, not copied: ``state`` is not to be used
        afterwards."""
        obj = cls.__new__(cls)
        obj.__dict__.update(_host={}, _stale=set(), _dev=None)
        for f in fields(FluidState):
            setattr(obj, f.name, getattr(state, f.name))
        dev = {name: cuda.to_device(np.ascontiguousarray(obj.__dict__["_host"][name])) for name in STATE}
        obj.__dict__["_dev"] = dev
        obj._upload_bound(obj.__dict__["_bound"])
        return obj

    @property
    def dev(self) -> dict:
        """The device arrays by name (:data:`STATE`, and bx, bv, bnormal, bghost, bbody)."""
        return self.__dict__["_dev"]

    def mark_stale(self, *names) -> None:
        """The device arrays ``names`` (all of :data:`STATE` when none) changed on the device."""
        self.__dict__["_stale"].update(names or STATE)

    def _upload_bound(self, b) -> None:
        dev = self.__dict__["_dev"]
        for name, key, dtype in BOUND_KEYS:
            dev[key] = cuda.to_device(np.ascontiguousarray(getattr(b, name), dtype))

    @property
    def bound(self):
        d = self.__dict__
        if d.get("_bound_stale"):
            b = d["_bound"]
            for name, key, _ in BOUND_KEYS[:4]:  # no kernel changes ``body``
                setattr(b, name, d["_dev"][key].copy_to_host())
            d["_bound_stale"] = False
        return d["_bound"]

    @bound.setter
    def bound(self, value):
        d = self.__dict__
        d["_bound"] = value
        d["_bound_stale"] = False
        if d.get("_dev") is not None:
            self._upload_bound(value)

    def bound_moved(self) -> None:
        """The boundary particles' x, v, normal and ghost changed on the device."""
        self.__dict__["_bound_stale"] = True

    @property
    def n_fluid(self) -> int:
        return self.dev["fluid_x"].shape[0]

    @property
    def n_bound(self) -> int:
        return self.dev["bx"].shape[0]
