"""The world model every stage shares: scene files, the relation registry, semantic contexts and
the safety map (the one artefact between understanding a scene and guarding motion).

Submodules are imported where used (``semsafe.world.scene``, ``semsafe.world.relations``,
``semsafe.world.semantic_context``, ``semsafe.world.safety_map``, ``semsafe.world.names``).
"""
