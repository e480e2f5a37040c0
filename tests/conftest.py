import os

# Headless rendering: MuJoCo reads MUJOCO_GL when it is first imported (and, for egl and
# osmesa, sets PYOPENGL_PLATFORM to match when it is unset).
os.environ.setdefault("MUJOCO_GL", "osmesa")
