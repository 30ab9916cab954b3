"""Package discovery: graspal (its ``graspal/app/conf`` links to the top-level ``conf/``), with the config groups'
folders, which hold YAML and no ``__init__.py``: namespace packages, so that setuptools ships them as packages."""

from setuptools import find_namespace_packages, setup

setup(packages=find_namespace_packages(include=["graspal", "graspal.*"], exclude=["*.__pycache__"]))
