"""The reader of the physiotherapy IMU data set at its address before 0.5: it lives in
`wooedtw.data.readers` now (`readers.physio_imu`); every name is
still reachable here."""

from .readers import physio_imu as _physio_imu


def __getattr__(name: str):
    for module in (_physio_imu,):
        if hasattr(module, name):
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
