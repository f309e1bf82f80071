"""Run by tests/all.sh under every other CPython 3.9+ the machine has, with the one abi3 wheel installed: the
module loads as the stable-ABI build and judges a committed crossing as under the main interpreter."""

import sys

import vdamp
import vdamp._vdamp

assert vdamp._vdamp.__file__ is not None and vdamp._vdamp.__file__.endswith(".abi3.so"), vdamp._vdamp.__file__
result = vdamp.check("fixtures/logs/front_degraded.csv")
assert result.verdict == "front_degraded", result
assert "The front axle's dampers are worn" in result.to_html()
print(f"abi3 wheel on Python {sys.version.split()[0]}: {result.verdict}")
