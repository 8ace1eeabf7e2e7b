"""The validated scene model (pydantic v2): the only place validation lives."""
from .camera import Camera
from .lights import DirectionalLight, Light, PointLight, SpotLight
from .material import Material
from .objects import Box, Cone, Cylinder, Mesh, Plane, SceneObject, Sphere, Torus
from .output import Output
from .scene import Scene
from .shadows import ShadowPlane, Shadows
from .texture import Bump, Procedural, Texture, TextureSource
from .transform import Transform

__all__ = [
    "Bump", "Box", "Camera", "Cone", "Cylinder", "DirectionalLight", "Light", "Material", "Mesh",
    "Output", "Plane", "PointLight", "Procedural", "Scene", "SceneObject", "ShadowPlane", "Shadows",
    "Sphere", "SpotLight", "Texture", "TextureSource", "Torus", "Transform",
]
