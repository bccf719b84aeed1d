"""The REST API's routers, dependencies and operations (the app is wired in service/server/app.py).

One router module per resource; a handler parses, calls one operation
(:mod:`antpath.service.server.api.operations` or the job manager) and returns a response model.
"""
