"""Web backend for the insect joint lab: FastAPI app serving the dashboard and API."""
