"""GTFS feeds as trips on routes (issue 12, item 1): :func:`load_feed` reads a feed (zip or
folder) with pandas and builds one :class:`~tractive.drive.route.Route` per trip - stop
positions along the shape (``shape_dist_traveled``, else the stops projected on the shape with
shapely on a local pyproj projection, else straight lines), dwell times, speed limits by route
type, elevation profiles - with the scheduled running times and the blocks. See ``docs/gtfs.md``.

Modules: ``tables`` (reading the feed, GTFS times), ``geometry`` (shapes in metres, stops
placed along them), ``options`` (:class:`ImportOptions`: limits by route type, elevation),
``dem`` (heights along the shapes from a DEM raster, with rasterio), ``frequencies`` (the
trips of ``frequencies.txt``), ``feed`` (:func:`load_feed`, :class:`Feed`, :class:`GtfsTrip`).
"""

from __future__ import annotations

from tractive.gtfs.feed import Feed, GtfsTrip, load_feed
from tractive.gtfs.options import ImportOptions, read_elevation

__all__ = ["Feed", "GtfsTrip", "ImportOptions", "load_feed", "read_elevation"]
