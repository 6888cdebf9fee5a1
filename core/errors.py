"""Exceptions the core raises. Every message says what is wrong and where."""


class SceneError(ValueError):
    """The scene (or a scene file) describes something that cannot be rendered."""


class SettingsError(ValueError):
    """A render setting is out of range."""


class SceneWarning(UserWarning):
    """Something in the scene was replaced by a stand-in (a missing texture, say)."""


class BudgetWarning(UserWarning):
    """The render settings were changed to fit the memory budget (a smaller chunk size)."""
