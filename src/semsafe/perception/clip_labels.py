"""Open-vocabulary labels for map objects with CLIP, against the ScanNet200 categories.

Fusion keeps each object's colour crops of its largest detections when asked to
(``FusionParameters(crops_per_object=CROPS_PER_OBJECT)``). The labeller embeds
every crop with CLIP's image encoder and every category with its text encoder (the prompt "a
photo of a {category}."), averages an object's unit image embeddings and gives it the
category of highest cosine similarity; objects without crops keep their label. Labels replace
the votes (``label_votes = {category: detections}``) and the objects are renamed by label.

The default categories are the 200 of the ScanNet200 benchmark (``data/``); any list works.
The weights are the user's: ``from_checkpoint`` loads an OpenCLIP model from a local file and
never downloads (``pip install "semsafe[clip]"``). The encoders are plain callables, so any
other image-text model can stand in.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from semsafe.exceptions import SemsafeError
from semsafe.perception.object_map import ObjectMap

CROPS_PER_OBJECT = 3
"""Crops per object that fusion keeps for this labeller (``FusionParameters.crops_per_object``)."""


def scannet200_categories() -> tuple[str, ...]:
    """The 200 ScanNet200 category names, in the benchmark's order."""
    text = resources.files("semsafe.perception").joinpath("data/scannet200_categories.txt").read_text()
    return tuple(line.strip() for line in text.splitlines() if line.strip() and not line.startswith("#"))


def _unit(rows: np.ndarray) -> np.ndarray:
    rows = np.asarray(rows, dtype=float)
    return rows / np.maximum(np.linalg.norm(rows, axis=-1, keepdims=True), 1e-12)


@dataclass
class ClipLabeller:
    """Labels from an image encoder and a text encoder sharing one embedding space.

    Attributes:
        encode_images: RGB crops (h, w, 3) uint8 -> embeddings (N, D).
        encode_texts: prompts -> embeddings (M, D).
        categories: The label set.
        prompt: Text template for a category.
    """

    encode_images: Callable[[list[np.ndarray]], np.ndarray]
    encode_texts: Callable[[list[str]], np.ndarray]
    categories: Sequence[str] = ()
    prompt: str = "a photo of a {}."

    def __post_init__(self) -> None:
        self.categories = tuple(self.categories) or scannet200_categories()
        self._text = _unit(self.encode_texts([self.prompt.format(c) for c in self.categories]))

    def scores(self, crops: list[np.ndarray]) -> np.ndarray:
        """Cosine similarity (M,) of every category to the mean unit embedding of ``crops``."""
        return self._text @ _unit(_unit(self.encode_images(crops)).mean(axis=0))

    def label(self, object_map: ObjectMap) -> dict[str, tuple[str, float]]:
        """Relabel and rename ``object_map``'s objects in place; returns {new name: (category,
        similarity)} of the objects that had crops."""
        chosen = {}
        for o in object_map.objects:
            if not o.crops:
                continue
            s = self.scores([crop for _, crop in o.crops])
            k = int(np.argmax(s))
            o.label_votes = {self.categories[k]: o.detections}
            chosen[id(o)] = (self.categories[k], float(s[k]))
        object_map.name_by_labels()
        return {o.name: chosen[id(o)] for o in object_map.objects if id(o) in chosen}

    @classmethod
    def from_checkpoint(
        cls, checkpoint: str | Path, model: str = "ViT-B-32", categories: Sequence[str] = ()
    ) -> ClipLabeller:
        """An OpenCLIP ``model`` with the weights in the local file ``checkpoint``."""
        try:
            import open_clip
            import torch
        except ImportError as exc:
            raise SemsafeError('the CLIP labeller needs `pip install "semsafe[clip]"`') from exc
        if not Path(checkpoint).is_file():
            raise SemsafeError(f"CLIP checkpoint {checkpoint} is not a file (weights are never downloaded)")
        if model not in open_clip.list_models():
            raise SemsafeError(
                f"unknown OpenCLIP model {model!r}; known: {', '.join(open_clip.list_models())}"
            )
        net, _, preprocess = open_clip.create_model_and_transforms(model, pretrained=str(checkpoint))
        net.eval()
        tokenizer = open_clip.get_tokenizer(model)
        from PIL import Image

        def encode_images(crops: list[np.ndarray]) -> np.ndarray:
            batch = torch.stack([preprocess(Image.fromarray(c)) for c in crops])
            with torch.no_grad():
                return net.encode_image(batch).float().numpy()

        def encode_texts(texts: list[str]) -> np.ndarray:
            with torch.no_grad():
                return net.encode_text(tokenizer(texts)).float().numpy()

        return cls(encode_images, encode_texts, categories)
