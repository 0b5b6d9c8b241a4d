"""Vehicle impacts simulated in pybullet: vehicles and hardware are data, the world is built from
them, stepped at a fixed time step, and recorded as `VehicleChannels`, a `VehiclePath` and the
hardware's response (see docs/impact-models.md)."""
