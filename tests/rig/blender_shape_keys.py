# Usage: blender -b --factory-startup --python-exit-code 3 -P blender_shape_keys.py -- FILE.glb
# Imports a GLB with Blender's glTF importer and prints one line "SHAPEKEYS {json}":
# {"objects": [{"name", "type", "shape_keys": [names...]}], "actions": [names...]}
import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still uses numpy.bool, which numpy 1.24 (bookworm) removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
objects = []
for o in bpy.data.objects:
    keys = []
    if o.type == "MESH" and o.data.shape_keys:
        keys = [k.name for k in o.data.shape_keys.key_blocks]
    objects.append({"name": o.name, "type": o.type, "shape_keys": keys})
print("SHAPEKEYS " + json.dumps({"objects": objects, "actions": [a.name for a in bpy.data.actions]}))
