"""What a screenshot of the rviz view shows: how many pixels carry each expected colour.

rviz shades a marker facing the camera to about 0.9 of its colour, so a pixel
counts for a colour when it is that colour scaled by a brightness between
MIN_BRIGHTNESS and MAX_BRIGHTNESS, within TOLERANCE (0..255 units) per channel.
Used by scripts/rviz_screenshot (to know when rviz has drawn the map) and by the
screenshot test (to check the map and the bot colours are on screen).
"""
import numpy as np

from city_rescue.monitoring import viz_markers as viz

MIN_BRIGHTNESS, MAX_BRIGHTNESS = 0.75, 1.05
TOLERANCE = 10.0


def colour_mask(image_rgb, colour):
    """Boolean mask of the pixels (H, W) showing `colour` ((r, g, b[, a]) in 0..1)."""
    pixels = image_rgb.reshape(-1, 3).astype(float)
    target = np.asarray(colour[:3], dtype=float) * 255.0
    brightness = pixels @ target / max(float(target @ target), 1e-9)
    residual = np.abs(pixels - brightness[:, None] * target[None, :]).max(axis=1)
    mask = (brightness >= MIN_BRIGHTNESS) & (brightness <= MAX_BRIGHTNESS) & (residual <= TOLERANCE)
    return mask.reshape(image_rgb.shape[:2])


def colour_counts(image_rgb, colours):
    """{name: pixel count} for colours = {name: (r, g, b[, a])}."""
    return {name: int(colour_mask(image_rgb, colour).sum()) for name, colour in colours.items()}


def tile_colour_counts(image_rgb):
    """Pixels per distinct tile colour, keyed by the first kind using that colour."""
    colours = {}
    for kind, colour in viz.TILE_COLORS.items():
        if colour not in colours.values():
            colours[kind] = colour
    return colour_counts(image_rgb, colours)


def bot_colour_counts(image_rgb):
    return colour_counts(image_rgb, viz.BOT_COLORS)


def is_blank(image_rgb):
    """True when the image is one flat colour (nothing drawn, or no window at all)."""
    flat = image_rgb.reshape(-1, 3)
    return bool((flat == flat[0]).all())
