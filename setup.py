"""Build step of lqgltr: the compiled mission kernel (everything else is in pyproject.toml).

``lqgltr/mission/_ckernel.c`` becomes the extension ``lqgltr.mission._ckernel`` (see
lqgltr/mission/native.py). It is compiled without fast-math and without FMA contraction, so its
numbers are bitwise those of the numba kernel. A machine without a C compiler still installs:
the build of the extension is skipped with a warning and the mission layer uses the numba kernel
(compiled on the first run instead).
"""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class OptionalBuildExt(build_ext):
    """Build the kernel if a C compiler is there; otherwise warn and install without it."""

    def run(self):
        try:
            super().run()
        except Exception as exc:  # noqa: BLE001 - any compiler failure: fall back to numba
            self.warn(f"lqgltr: compiled mission kernel not built ({exc}); the numba kernel is used")

    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as exc:  # noqa: BLE001
            self.warn(f"lqgltr: compiled mission kernel not built ({exc}); the numba kernel is used")


setup(
    ext_modules=[
        Extension(
            "lqgltr.mission._ckernel",
            sources=["lqgltr/mission/_ckernel.c"],
            extra_compile_args=["-O3", "-ffp-contract=off", "-fno-fast-math"],
        )
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
