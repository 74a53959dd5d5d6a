"""API routers, each mounted by ``app.main.create_app``."""
