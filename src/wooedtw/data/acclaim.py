"""The reader of ASF/AMC at its address before 0.5; it lives in
`wooedtw.data.readers` now (`readers.acclaim`)."""

from ._moved import forwarding
from .readers import acclaim

__getattr__ = forwarding(__name__, acclaim)
