"""The body of POST /render/animation (docs/animation.md): a scene, its frames, tracks and a turntable.

`AnimationRequest` is validated where scenes are (app/validation.py), so an
animation body gets the same size bounds, worker processes and 422s as a
/render body, its errors' `loc` under `scene`, `tracks` and so on. The scene
as sent (its JSON object) is kept beside the validated one: each frame is
that object with the tracks' values set (renderer/animation.py), validated
again as a scene by app/routes/animation.py once the frame limits have
been checked, the parts no track touches taken from the validated one.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import Field, PrivateAttr, StrictInt, field_validator, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError, ValidationError

from renderer.animation import TrackError, check_keys
from renderer.scene import Scene
from renderer.scene.base import StrictModel
from renderer.scene.types import Finite

# Bounds of the request's lists, before any frame is made (the frames themselves: app/settings.py).
MAX_TRACKS = 64
MAX_KEYS = 256
MAX_PATH_CHARS = 200
MAX_FPS = 100          # GIF counts frame durations in hundredths of a second
MIN_FPS = 0.1          # a frame of 10 s: APNG writes a frame's delay as a 16-bit count of milliseconds

Number = Union[StrictInt, Annotated[float, Field(strict=True, allow_inf_nan=False)]]
KeyValue = Union[Number, list[Number]]


class Track(StrictModel):
    """One parameter animated over the frames."""

    path: str = Field(min_length=1, max_length=MAX_PATH_CHARS, pattern=r"^[A-Za-z0-9_]+(\.[A-Za-z0-9_]+)*$",
                      description="A dotted path into the scene's JSON, as the playground writes them: "
                                  "`objects.0.material.shininess` (a number indexes a list).",
                      examples=["objects.0.material.shininess"])
    keys: list[tuple[Finite, KeyValue]] = Field(
        min_length=1, max_length=MAX_KEYS,
        description="(time, value) pairs, times increasing in [0, 1]; linear between keys, the end keys' values "
                    "outside them. Values are numbers or same-length lists of numbers (element-wise).",
        examples=[[[0, 1], [1, 128]]])

    @model_validator(mode="after")
    def _keys(self) -> "Track":
        try:
            check_keys(self.keys)
        except TrackError as exc:
            raise PydanticCustomError("track_keys", str(exc), {}) from None
        return self


class Turntable(StrictModel):
    """The camera orbits its target about its up axis over the animation."""

    degrees: Finite = Field(360.0, description="The orbit's angle from the first frame to the last, in degrees "
                                                "(right-handed about camera.up).")


class AnimationRequest(StrictModel):
    """A scene and how it changes from frame to frame."""

    scene: Scene = Field(description="The scene, as POST /render takes it; the tracks change it frame by frame.")
    frames: StrictInt = Field(24, ge=1, description="Frames N; frame i is at time i / (N - 1), a single frame at "
                                                    "time 0. At most the server's `max_animation_frames`, and "
                                                    "frames × width × height at most `max_animation_pixels`.")
    fps: Finite = Field(12.0, ge=MIN_FPS, le=MAX_FPS, description="Frames per second of playback.")
    format: Literal["webp", "apng", "gif"] = Field(
        "webp", description="webp (animated WebP), apng (animated PNG, lossless) or gif (an adaptive palette "
                            "of 256 colours per frame). It replaces the scene's `output.format`.")
    quality: Optional[StrictInt] = Field(
        None, ge=1, le=100, description="webp only: lossy at this quality; absent, lossless. It replaces the "
                                        "scene's `output.quality`.")
    tracks: list[Track] = Field([], max_length=MAX_TRACKS, description="The parameters animated.")
    turntable: Optional[Turntable] = Field(None, description="Orbit the camera about its target.")
    _raw_scene: dict = PrivateAttr(default_factory=dict)

    @model_validator(mode="wrap")
    @classmethod
    def _keep_raw_scene(cls, data: Any, handler):
        value = handler(data)
        if isinstance(data, dict) and isinstance(data.get("scene"), dict):
            value._raw_scene = data["scene"]
        return value

    @field_validator("tracks", mode="before")
    @classmethod
    def _count_limit(cls, v: Any) -> Any:
        # Before the items validate: a long list costs one error, not one per item.
        if isinstance(v, list) and len(v) > MAX_TRACKS:
            raise PydanticCustomError("too_long", f"{len(v)} tracks is over the limit of {MAX_TRACKS}",
                                      {"max_length": MAX_TRACKS, "actual_length": len(v)})
        return v

    @model_validator(mode="after")
    def _format_options(self) -> "AnimationRequest":
        errors = []
        if self.quality is not None and self.format != "webp":
            errors.append(InitErrorDetails(
                type=PydanticCustomError("quality_format", f"quality applies to webp only, not {self.format}", {}),
                loc=("quality",), input=self.quality))
        if self.format == "gif" and self.scene.output.alpha:
            errors.append(InitErrorDetails(
                type=PydanticCustomError("alpha_format", "output.alpha needs webp or apng: the GIF written here "
                                                         "has no alpha channel", {}),
                loc=("scene", "output", "alpha"), input=True))
        if errors:
            raise ValidationError.from_exception_data("AnimationRequest", errors)
        return self

    @property
    def raw_scene(self) -> dict:
        """The scene's JSON object as it came in the body."""
        return self._raw_scene
