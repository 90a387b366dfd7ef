"""Prints where a module goes under an installation prefix (argv[1]) for this interpreter, relative
to the prefix: the site directory on sys.path under that prefix, else lib/pythonX.Y/site-packages."""
import os
import sys

prefix = os.path.abspath(sys.argv[1])
version = "python%d.%d" % sys.version_info[:2]
for path in sys.path:
    if path.startswith(prefix + os.sep) and path.endswith(("site-packages", "dist-packages")):
        if os.path.basename(os.path.dirname(path)) == version:
            print(os.path.relpath(path, prefix))
            break
else:
    print(os.path.join("lib", version, "site-packages"))
