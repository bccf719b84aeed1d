"""The HTTP server.

The FastAPI app, its routers (``api/``), the API models, the one mapping
of domain errors to problem documents, and the workbench's static routes.
"""
