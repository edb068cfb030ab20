"""Scene description from images, with a vision-language model behind the same server.

``describe_scene`` sends the images (PNG or JPEG, as base64 data URLs in the chat-completions
``image_url`` format) and asks for ``{"scene": "...", "objects": ["...", ...]}``: a short
scene description and the names of the objects on the work surface. A failed request or an
answer outside that schema raises ``ReasoningError``: without the objects there is nothing
to reason about, so the user must give them (``--objects``) instead.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

from semsafe.exceptions import ReasoningError
from semsafe.reasoning.chat_client import ChatClient

PROMPT = (
    "These images show a robot's workspace. Answer with one JSON object "
    '{"scene": "<a short description, e.g. home office desk>", "objects": ["<object name>", ...]} '
    "naming every object on the work surface with a short common name (add the state that matters "
    'for safety: "lit candle", "glass of water", "sink filled with water").'
)
MEDIA_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}


def describe_scene(images: list[str | Path], client: ChatClient) -> tuple[str, list[str]]:
    """(scene description, object names) seen in ``images`` by the server's VLM."""
    content: list[dict] = [{"type": "text", "text": PROMPT}]
    for image in images:
        path = Path(image)
        media = MEDIA_TYPES.get(path.suffix.lower())
        if media is None:
            raise ReasoningError(f"{path}: images must be .png or .jpg")
        try:
            data = base64.b64encode(path.read_bytes()).decode()
        except OSError as exc:
            raise ReasoningError(f"{path}: cannot read image: {exc.strerror}") from exc
        content.append({"type": "image_url", "image_url": {"url": f"data:{media};base64,{data}"}})
    reply = client.complete([{"role": "user", "content": content}])
    if reply.error:
        raise ReasoningError(f"scene description failed: {reply.error}; give the objects with --objects")
    try:
        doc = json.loads(reply.text)
        scene, objects = doc.get("scene", ""), doc["objects"]
    except (ValueError, KeyError, AttributeError, TypeError) as exc:
        raise ReasoningError("scene description is not {scene, objects} JSON; give --objects") from exc
    if not (isinstance(objects, list) and objects and all(isinstance(o, str) and o.strip() for o in objects)):
        raise ReasoningError("scene description named no objects; give them with --objects")
    return str(scene), [o.strip() for o in objects]
