"""Builds the compiled kernels; everything else is in pyproject.toml."""

import numpy
from Cython.Build import cythonize
from setuptools import Extension, setup

extensions = [
    Extension(
        f"mrexplore.{name}",
        [f"src/mrexplore/{name}.pyx"],
        include_dirs=[numpy.get_include()],
        define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
        # no contraction of a * b + c into FMA on any target: the kernels keep the float operations of
        # the code they replaced (and of their twins), which the tests compare bit for bit
        extra_compile_args=["-O3", "-ffp-contract=off"],
        language="c++",
    )
    for name in ("_kernels", "_rollout", "_rrt_filter", "_rrt", "_baselines")
]

setup(ext_modules=cythonize(extensions, language_level=3))
