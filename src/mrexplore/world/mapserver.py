"""map_server files: read a ``.yaml`` + PGM/PNG map as map_server does, write one as map_saver does.

Image row 0 is the *top* (max y) while grid row 0 is the *south* edge (:mod:`mrexplore.grid`); the
one flip between the two is here, in :func:`read_map_yaml` and :func:`write_map`.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from mrexplore.errors import MapError
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyMap

# map_saver (noetic): cells 0..25 are saved free 254, >= 65 occupied 0, the rest unknown 205; read
# back with its thresholds 0.65 / 0.196 (205 -> p = 0.19608 > 0.196: unknown), they round-trip.
SAVE_FREE, SAVE_OCCUPIED, SAVE_UNKNOWN = 254, 0, 205
SAVER_FREE_MAX, SAVER_OCCUPIED_MIN = 25, 65
SAVE_OCCUPIED_THRESH, SAVE_FREE_THRESH = 0.65, 0.196


def _meta_number(meta: dict, key: str, where: str, default: float | None = None) -> float:
    value = meta.get(key, default)
    if value is None:
        raise MapError(f"{where}: no '{key}' given")
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise MapError(f"{where}: '{key}' must be a number, not {value!r}")
    return float(value)


def _map_meta(meta: dict, where: str) -> tuple[str, float, float, float, bool, float, float]:
    """Checked ``(image, resolution, origin_x, origin_y, negate, occupied_th, free_th)``."""
    image = meta.get("image")
    if not isinstance(image, str) or not image.strip():
        raise MapError(f"{where}: no 'image' given (the file name of the PGM/PNG)")
    res = _meta_number(meta, "resolution", where)
    if res <= 0:
        raise MapError(f"{where}: 'resolution' must be > 0, not {res:g}")
    origin = meta.get("origin")
    # map_server reads exactly three numbers (yaml-cpp throws on a shorter list): so do we
    if not isinstance(origin, list) or len(origin) != 3:
        raise MapError(f"{where}: 'origin' must be [x, y, yaw] (3 numbers, as map_server "
                       f"requires), not {origin!r}")
    ox, oy, yaw = (_meta_number({"origin": v}, "origin", where) for v in origin)
    if yaw != 0.0:
        raise MapError(f"{where}: origin yaw {yaw:g} is not supported (only unrotated maps)")
    negate = meta.get("negate", 0)
    if negate not in (0, 1):
        raise MapError(f"{where}: 'negate' must be 0 or 1, not {negate!r}")
    occupied = _meta_number(meta, "occupied_thresh", where, SAVE_OCCUPIED_THRESH)
    free = _meta_number(meta, "free_thresh", where, SAVE_FREE_THRESH)
    if not 0.0 <= free <= occupied <= 1.0:
        raise MapError(
            f"{where}: bad thresholds free_thresh {free:g}, occupied_thresh {occupied:g} "
            "(need 0 <= free_thresh <= occupied_thresh <= 1)"
        )
    if meta.get("mode", "trinary") != "trinary":
        raise MapError(f"{where}: mode {meta['mode']!r} is not supported (only 'trinary')")
    return image.strip(), res, ox, oy, bool(negate), occupied, free


# The first bytes of the image files map_server users hand it: PNM (P1-P6, PGM is P2 / P5), PNG,
# and the other formats SDL_image and Pillow both read (BMP, GIF, JPEG, TIFF).
_IMAGE_MAGIC = (b"P1", b"P2", b"P3", b"P4", b"P5", b"P6", b"\x89PNG", b"BM", b"GIF8",
                b"\xff\xd8\xff", b"II*\x00", b"MM\x00*")


def _head(path: Path, where: str, name: str) -> bytes:
    """The first bytes of the image file (MapError if it cannot be opened)."""
    try:
        with open(path, "rb") as file:
            return file.read(8)
    except FileNotFoundError:
        raise MapError(f"{where}: {name} not found") from None
    except IsADirectoryError:
        raise MapError(f"{where}: {name} is a folder, not an image") from None
    except OSError as exc:
        raise MapError(f"{where}: {name} cannot be read ({exc.strerror or exc})") from None


def _not_an_image(head: bytes, where: str, name: str) -> MapError:
    shown = repr(head[:4]) + ("..." if len(head) > 4 else "")
    return MapError(f"{where}: {name} is not a PGM/PNG image (starts with {shown})")


def _read_grey(path: Path, where: str) -> np.ndarray:
    """Grey levels ``(H, W)`` 0..255 of an 8-bit image, row 0 at the top (colour: band mean)."""
    name = f"image {str(path)!r}"
    head = _head(path, where, name)
    if not head.startswith(_IMAGE_MAGIC):  # text, a YAML, an archive: say how it starts
        raise _not_an_image(head, where, name)
    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            usable = (
                img
                if mode in ("L", "LA", "RGB", "RGBA") or mode[0] in "IF"
                else img.convert("RGBA")
            )
            pixels, bands = np.asarray(usable, dtype=np.float64), usable.getbands()
    except FileNotFoundError:
        raise MapError(f"{where}: {name} not found") from None
    except UnidentifiedImageError:  # an image's first bytes, but no format Pillow knows follows
        raise _not_an_image(head, where, name) from None
    except (OSError, SyntaxError, ValueError) as exc:
        raise MapError(f"{where}: {name} is truncated or unreadable "
                       f"({' '.join(str(exc).split())})") from None
    if mode.startswith(("I", "F")):
        raise MapError(f"{where}: {name} has {mode} pixels (only 8-bit images)")
    if pixels.ndim == 3:  # map_server averages the colour channels and ignores alpha (trinary)
        pixels = pixels[:, :, [i for i, band in enumerate(bands) if band != "A"]].mean(axis=2)
    return pixels


def read_map_yaml(path: Path | str) -> OccupancyMap:
    """Read a map_server map (``.yaml`` + PGM/PNG image), thresholded as map_server does.

    A pixel ``v`` has occupancy ``p = (255 - v) / 255`` (``v / 255`` if ``negate`` is 1): occupied
    if ``p > occupied_thresh``, free if ``p < free_thresh``, else unknown (mode ``trinary``, the
    only one supported). ``image`` is relative to the yaml's folder; ``negate``,
    ``occupied_thresh`` and ``free_thresh`` default to map_saver's 0, 0.65 and 0.196.

    Raises:
        MapError: naming the file and the problem, for anything that is not a readable map.
    """
    path = Path(path)
    where = f"map {str(path)!r}"
    import yaml  # only map and scenario files need it

    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MapError(f"{where}: file not found") from None
    except yaml.YAMLError as exc:
        raise MapError(f"{where}: not valid YAML ({' '.join(str(exc).split())})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{where}: cannot be read ({exc})") from None
    if not isinstance(meta, dict):
        raise MapError(f"{where}: not a map_server YAML mapping (image, resolution, origin, ...)")
    image, res, ox, oy, negate, occupied_thresh, free_thresh = _map_meta(meta, where)
    grey = _read_grey(path.parent / image, where)
    p = grey / 255.0 if negate else (255.0 - grey) / 255.0
    data: np.ndarray = np.full(grey.shape, UNKNOWN, dtype=np.int8)
    data[p > occupied_thresh] = OCCUPIED
    data[p < free_thresh] = FREE
    rows, cols = data.shape
    spec = GridSpec(rows=rows, cols=cols, resolution=res, origin_x=ox, origin_y=oy)
    return OccupancyMap(data=np.ascontiguousarray(data[::-1]), spec=spec)  # the one flip


def write_map(stem: Path | str, grid: OccupancyMap) -> tuple[Path, Path]:
    """Write ``stem.pgm`` (P5) + ``stem.yaml`` as map_saver does; returns both paths.

    A FREE/OCCUPIED/UNKNOWN grid reads back from :func:`read_map_yaml` unchanged.
    """
    stem = Path(stem)
    if stem.suffix.lower() in (".pgm", ".yaml", ".yml"):
        stem = stem.with_suffix("")
    pgm, yml = stem.with_name(stem.name + ".pgm"), stem.with_name(stem.name + ".yaml")
    spec, values = grid.spec, grid.data
    pixels = np.full(values.shape, SAVE_UNKNOWN, dtype=np.uint8)
    pixels[(values >= 0) & (values <= SAVER_FREE_MAX)] = SAVE_FREE
    pixels[values >= SAVER_OCCUPIED_MIN] = SAVE_OCCUPIED
    header = f"P5\n# CREATOR: mrexplore {spec.resolution:.3f} m/pix\n{spec.cols} {spec.rows}\n255\n"
    pgm.parent.mkdir(parents=True, exist_ok=True)
    pgm.write_bytes(header.encode("ascii") + np.ascontiguousarray(pixels[::-1]).tobytes())
    image = pgm.name if re.fullmatch(r"[\w.\-]+", pgm.name, re.ASCII) else json.dumps(pgm.name)
    res, ox, oy = float(spec.resolution), float(spec.origin_x), float(spec.origin_y)
    yml.write_text(
        f"image: {image}\nresolution: {res!r}\norigin: [{ox!r}, {oy!r}, 0.0]\nnegate: 0\n"
        f"occupied_thresh: {SAVE_OCCUPIED_THRESH}\nfree_thresh: {SAVE_FREE_THRESH}\n",
        encoding="utf-8",
    )
    return pgm, yml
