# Map and drone plugins (perception and executive issues) are added here.
