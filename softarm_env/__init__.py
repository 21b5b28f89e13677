"""softarm-env: MuJoCo/Gymnasium soft robot arms made of elastic rods, and their analytical elastica.

Importing the package is cheap: it registers the environment ids and imports nothing heavy.
"""

__version__ = "0.1.0"
