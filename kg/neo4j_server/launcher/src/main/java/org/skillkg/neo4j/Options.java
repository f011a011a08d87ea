package org.skillkg.neo4j;

import java.nio.file.Path;
import java.util.regex.Pattern;

/** Command-line options of the launcher. */
record Options(Path home, String host, int port, String user, String password, long pagecacheMb) {
    static final String USAGE =
            "usage: java -jar skillkg-neo4j-launcher.jar --home DIR --port N [--host 127.0.0.1]"
                    + " [--user neo4j] [--pagecache MB]   (password in $"
                    + Launcher.PASSWORD_ENV
                    + ")";

    private static final Pattern USER_NAME = Pattern.compile("[A-Za-z0-9_][A-Za-z0-9_.@-]*");
    private static final int MIN_PASSWORD_LENGTH = 8;

    static Options parse(String[] args, String password) {
        Path home = null;
        String host = "127.0.0.1";
        Integer port = null;
        String user = "neo4j";
        long pagecacheMb = 128;
        for (int i = 0; i < args.length; i += 2) {
            String name = args[i];
            if (i + 1 >= args.length) {
                throw new IllegalArgumentException("option " + name + " needs a value");
            }
            String value = args[i + 1];
            switch (name) {
                case "--home" -> home = Path.of(value).toAbsolutePath();
                case "--host" -> host = value;
                case "--port" -> port = parseInt(name, value, 1, 65535);
                case "--user" -> user = value;
                case "--pagecache" -> pagecacheMb = parseInt(name, value, 8, 1 << 20);
                default -> throw new IllegalArgumentException("unknown option " + name);
            }
        }
        if (home == null) {
            throw new IllegalArgumentException("--home is required");
        }
        if (port == null) {
            throw new IllegalArgumentException("--port is required");
        }
        if (!USER_NAME.matcher(user).matches()) {
            throw new IllegalArgumentException("bad user name " + user);
        }
        if (password == null || password.codePoints().count() < MIN_PASSWORD_LENGTH) {
            throw new IllegalArgumentException(
                    "$" + Launcher.PASSWORD_ENV + " must hold a password of at least "
                            + MIN_PASSWORD_LENGTH + " characters");
        }
        return new Options(home, host, port, user, password, pagecacheMb);
    }

    private static int parseInt(String name, String value, int min, int max) {
        try {
            int parsed = Integer.parseInt(value);
            if (parsed < min || parsed > max) {
                throw new NumberFormatException();
            }
            return parsed;
        } catch (NumberFormatException e) {
            throw new IllegalArgumentException(
                    name + " needs an integer in [" + min + ", " + max + "], got " + value);
        }
    }

    @Override
    public String toString() {
        // Never print the password.
        return "Options[home=" + home + ", host=" + host + ", port=" + port + ", user=" + user
                + ", pagecacheMb=" + pagecacheMb + "]";
    }
}
