"""From particles to pictures: POV-Ray scenes, previews, video, contact sheets."""
