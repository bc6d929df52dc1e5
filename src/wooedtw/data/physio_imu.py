"""The reader of the physiotherapy IMU data set at its address before 0.5; it lives in
`wooedtw.data.readers` now (`readers.physio_imu`)."""

from ._moved import forwarding
from .readers import physio_imu

__getattr__ = forwarding(__name__, physio_imu)
