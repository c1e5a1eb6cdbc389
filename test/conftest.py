import os
import sys

# Tests import the package from the source tree and the test helpers from this folder.
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.dirname(HERE)]
